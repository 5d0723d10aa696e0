// Assembling one dialogue from one annotation's items (labelstudio_assemble.h).
#include "labelstudio_assemble.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "imdial/formats/imdial_io.h"
#include "imdial/formats/text.h"
#include "imdial/formats/union_find.h"

namespace imdial::converters::ls {
namespace {

constexpr double kPercentEps = 0.01;  // tolerance on [0, 100] (percent)

std::string trim(std::string_view s) {
  auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

// Region id -> index, for the few boxes of one annotation: a sorted vector of views into the
// items (which outlive it), not a hash map allocating a node per region. First insert wins.
class RegionIndex {
  template <class Entries>  // const or not
  static auto lower(Entries& entries, std::string_view id) {
    return std::lower_bound(entries.begin(), entries.end(), id, [](const auto& e, std::string_view k) { return e.first < k; });
  }

 public:
  std::pair<std::size_t, bool> emplace(std::string_view id, std::size_t value) {
    auto it = lower(entries_, id);
    if (it != entries_.end() && it->first == id) return {it->second, false};
    entries_.insert(it, {id, value});
    return {value, true};
  }
  const std::size_t* find(std::string_view id) const {
    auto it = lower(entries_, id);
    return it != entries_.end() && it->first == id ? &it->second : nullptr;
  }

 private:
  std::vector<std::pair<std::string_view, std::size_t>> entries_;
};

// The box of one region id: its first item (path, id, labels) and what later items with the
// same id add (a `labels` item, a per-region text area repeating the geometry).
struct BoxParts {
  std::size_t first = 0;     // item index
  std::size_t geometry = 0;  // the first of its items with a rectangle (`first` when none has one)
  int merged_labels = -1;    // index into the merged label lists; -1: the first item's labels
};

// A region of the record being built: its boxes (indices into the BoxParts) and their roles.
struct RegionBuild {
  std::vector<std::size_t> boxes;
  std::vector<BoxRole> roles;
  Region region;
};

}  // namespace

PixelRect percent_to_pixels(double x, double y, double w, double h, double rotation, Size size) {
  const double W = size.width, H = size.height;
  PixelRect r;
  if (rotation == 0) {
    // Both corners straight from the percent values; a negative size is normalised.
    // Snapped: 83.95833333333334 % of 480 is 403.00000000000006, and the annotator drew 403.
    double x1 = snap_micro(x * W / 100), x2 = snap_micro((x + w) * W / 100), y1 = snap_micro(y * H / 100),
           y2 = snap_micro((y + h) * H / 100);
    if (x2 < x1) std::swap(x1, x2);
    if (y2 < y1) std::swap(y1, y2);
    r.box = {x1, y1, x2, y2};
    r.x = x1;
    r.y = y1;
    r.w = x2 - x1;
    r.h = y2 - y1;
    return r;
  }
  r.x = snap_micro(x * W / 100);
  r.y = snap_micro(y * H / 100);
  r.w = snap_micro(w * W / 100);
  r.h = snap_micro(h * H / 100);
  r.box = enclose_rotated(r.x, r.y, r.w, r.h, rotation);
  r.box = {snap_micro(r.box.x1), snap_micro(r.box.y1), snap_micro(r.box.x2), snap_micro(r.box.y2)};
  // Normalise a negative size by moving the corner along the rotated axes (same rectangle).
  const double t = rotation * std::numbers::pi / 180.0;
  if (r.w < 0) {
    r.x += r.w * std::cos(t);
    r.y += r.w * std::sin(t);
    r.w = -r.w;
  }
  if (r.h < 0) {
    r.x -= r.h * std::sin(t);
    r.y += r.h * std::cos(t);
    r.h = -r.h;
  }
  return r;
}

AssembledDialogue assemble_dialogue(std::span<const Item> items, const LabelStudioMapping& mapping,
                                    const ImageFacts& image, const DialogueContext& context,
                                    const IngestOptions& options) {
  AssembledDialogue out;
  const AnnotationMeta& ann = *context.annotation;
  const std::string_view where = context.where;
  auto fail = [&](std::string field, std::string message) {
    out.error = make_error(std::move(message), std::move(field));
    return std::move(out);
  };
  auto skip = [&](std::string reason) {
    out.skip = std::move(reason);
    return std::move(out);
  };
  auto warn = [&](std::string kind, std::string detail) { out.warnings.push_back({std::move(kind), std::move(detail)}); };
  auto at_region = [&](const std::string& region) { return std::string(where) + ": region " + region; };

  Record rec;
  rec.image.file = image.file;
  rec.image.sha256 = image.sha256;
  rec.cloud = context.cloud;

  // Regions: gather box parts by region id.
  std::vector<BoxParts> boxes;
  std::vector<std::vector<std::string>> merged;  // labels of boxes made of several items
  RegionIndex by_id;
  auto labels_of = [&](const BoxParts& b) -> const std::vector<std::string>& {
    return b.merged_labels < 0 ? items[b.first].labels : merged[static_cast<std::size_t>(b.merged_labels)];
  };
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Item& it = items[i];
    if (it.kind != Item::Kind::kBox) continue;
    auto [b, fresh] = by_id.emplace(it.region, boxes.size());
    if (fresh) {
      boxes.push_back({i, i, -1});
      continue;
    }
    BoxParts& base = boxes[b];
    for (const auto& l : it.labels) {
      const auto& have = labels_of(base);
      if (std::find(have.begin(), have.end(), l) != have.end()) continue;
      if (base.merged_labels < 0) {
        merged.push_back(have);
        base.merged_labels = static_cast<int>(merged.size() - 1);
      }
      merged[static_cast<std::size_t>(base.merged_labels)].push_back(l);
    }
    if (!items[base.geometry].has_geometry && it.has_geometry) base.geometry = i;
  }
  auto first = [&](std::size_t k) -> const Item& { return items[boxes[k].first]; };
  auto geometry = [&](std::size_t k) -> const Item& { return items[boxes[k].geometry]; };

  // Size: every region's original size must agree with each other and with the image.
  std::optional<Size> size;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const Item& g = geometry(k);
    if (!g.size) continue;
    if (size && *size != *g.size)
      return fail(first(k).path() + ".original_width",
                  std::to_string(g.size->width) + "x" + std::to_string(g.size->height) + " differs from " +
                      std::to_string(size->width) + "x" + std::to_string(size->height) +
                      " given by another region of the same image");
    size = g.size;
  }
  std::optional<Size> check;
  std::optional<Size> decoded;
  if (image.opened && size) {
    check = size;  // at commit: the decode need not be done yet
  } else if (image.opened) {
    if (!image.decoded) {  // the size is needed now
      out.needs_decoded_size = true;
      return out;
    }
    decoded = image.decoded;
  }
  if (!size && decoded) {
    const bool any_missing = std::any_of(boxes.begin(), boxes.end(), [&](const BoxParts& b) { return !items[b.geometry].size; });
    if (any_missing && !boxes.empty()) warn("original_width/height missing; decoded image size used", std::string(where));
    size = decoded;
  }
  if (!size) {
    if (options.no_images) return fail(boxes.empty() ? std::string("result") : first(0).path() + ".original_width",
                                   "missing: with --no-images the image's size comes from original_width/original_height");
    if (!boxes.empty()) return fail(first(0).path() + ".original_width", "missing, and no --images folder to read the image's size from");
    size = Size{0, 0};
  }
  rec.image.width = size->width;
  rec.image.height = size->height;

  // Roles per box, pixels.
  std::vector<std::vector<BoxRole>> roles(boxes.size());
  std::vector<Box> px(boxes.size());
  std::vector<bool> keep(boxes.size(), true);
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const Item& it = first(k);
    const Item& g = geometry(k);
    const std::vector<std::string>& labels = labels_of(boxes[k]);
    for (const auto& l : labels) {
      const auto* r = mapping.roles_of(l);
      if (!r) {
        if (!options.ignore_unknown)
          return fail(it.path() + ".value.rectanglelabels",
                      "unknown label '" + l + "' (not in the mapping); see --mapping or --ignore-unknown");
        out.skipped.push_back({std::string(context.task_id), ann.id, it.region, "unknown label '" + l + "' ignored"});
        continue;
      }
      for (const auto& role : *r)
        if (std::find(roles[k].begin(), roles[k].end(), role) == roles[k].end()) roles[k].push_back(role);
    }
    if (!g.has_geometry) return fail(it.path(), "labels for region '" + it.region + "' which has no rectangle");
    if (roles[k].empty()) {
      if (!options.ignore_unknown)
        return fail(it.path() + ".value", "box '" + it.region + "' has no label (expected one of the mapping's labels)");
      out.skipped.push_back({std::string(context.task_id), ann.id, it.region,
                             labels.empty() ? "box without a label" : "box with no known label skipped"});
      keep[k] = false;
      continue;
    }
    // Range checks in percent, before any repair (LS #2702: values x100 when saved too early).
    // The annotator's round trip keeps a box as drawn (outside the image or inverted): the curator
    // sees it with its finding and fixes it, and a save is validated like any record.
    const bool as_drawn = options.keep_boxes_as_drawn;
    auto out_of = [as_drawn](double v) { return !as_drawn && (v < -kPercentEps || v > 100 + kPercentEps); };
    const char* bad = out_of(g.x) ? "x" : out_of(g.y) ? "y" : nullptr;
    if (!bad && g.rotation == 0) bad = out_of(g.x + g.w) ? "width" : out_of(g.y + g.h) ? "height" : nullptr;
    if (bad)
      return fail(it.path() + ".value." + bad,
                  "outside [0, 100] percent (x=" + std::to_string(g.x) + ", y=" + std::to_string(g.y) +
                      ", width=" + std::to_string(g.w) + ", height=" + std::to_string(g.h) + ")");
    if (as_drawn && g.rotation == 0) {
      const double W = size->width, H = size->height;
      px[k] = {snap_micro(g.x * W / 100), snap_micro(g.y * H / 100), snap_micro((g.x + g.w) * W / 100),
               snap_micro((g.y + g.h) * H / 100)};
      continue;
    }
    if (g.w < 0 || g.h < 0) warn("negative width/height normalised", at_region(it.region));
    if (g.rotation != 0) warn("rotated rectangle replaced by its enclosing axis-aligned box", at_region(it.region));
    PixelRect r = percent_to_pixels(g.x, g.y, g.w, g.h, g.rotation, *size);
    Box b = r.box;
    const double ex = kPercentEps * size->width / 100, ey = kPercentEps * size->height / 100;
    if (!as_drawn && (b.x1 < -ex || b.y1 < -ey || b.x2 > size->width + ex || b.y2 > size->height + ey))
      return fail(it.path() + ".value", "the rotated rectangle leaves the image (" + to_string(b) + ")");
    Box c = as_drawn ? b : clip(b, *size);
    if (c != b) {
      warn("box clipped to the image (within the 0.01 % tolerance)", at_region(it.region));
      b = c;
    }
    if (options.round_pixels) b = {std::round(b.x1), std::round(b.y1), std::round(b.x2), std::round(b.y2)};
    if (!b.proper()) return fail(it.path() + ".value", "empty box (" + to_string(b) + ")");
    px[k] = b;
  }

  // Same-object links (relations, parentID) or, when there are none, IoU matching of the
  // redrawn stage boxes to the R_0 boxes.
  UnionFind same(boxes.size());
  RegionIndex index_of;
  for (std::size_t k = 0; k < boxes.size(); ++k)
    if (keep[k]) index_of.emplace(first(k).region, k);
  bool has_links = false;
  for (const Item& it : items) {
    if (it.kind != Item::Kind::kLink) continue;
    const std::size_t *a = index_of.find(it.from), *b = index_of.find(it.to);
    if (!a || !b) return fail(it.path(), "links region '" + (!a ? it.from : it.to) + "', which has no box");
    has_links = true;
    same.unite(static_cast<std::uint32_t>(*a), static_cast<std::uint32_t>(*b));
  }
  auto primary = [&](std::size_t k) {
    return std::any_of(roles[k].begin(), roles[k].end(), [](const BoxRole& r) {
      return r.kind == BoxRole::Kind::kTarget || (r.kind == BoxRole::Kind::kCandidate && r.round == 0);
    });
  };
  if (!has_links) {
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      if (!keep[k] || primary(k)) continue;
      double best = -1, second = -1;
      std::size_t best_j = 0, second_j = 0;
      for (std::size_t j = 0; j < boxes.size(); ++j) {
        if (!keep[j] || !primary(j)) continue;
        const double v = iou(px[k], px[j]);
        if (v > best) {
          second = best, second_j = best_j;
          best = v, best_j = j;
        } else if (v > second) {
          second = v, second_j = j;
        }
      }
      if (best >= mapping.iou_threshold) {
        if (second >= mapping.iou_threshold && best - second < 1e-9)
          return fail(first(k).path(), "box '" + first(k).region + "' matches the R_0 boxes '" + first(best_j).region +
                                           "' and '" + first(second_j).region + "' equally (IoU " +
                                           std::to_string(best) + "); link it with a relation");
        same.unite(static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(best_j));
      } else {
        warn("stage box matches no R_0 box (IoU below the threshold); kept as its own region", at_region(first(k).region));
      }
    }
  }
  // Regions in order of their first box.
  std::vector<RegionBuild> regs;
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<std::size_t> reg_of_root(boxes.size(), kNone);  // roots are box indices
  std::vector<std::size_t> reg_of_box(boxes.size(), 0);
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    if (!keep[k]) continue;
    std::size_t& reg = reg_of_root[same.find(static_cast<std::uint32_t>(k))];
    if (reg == kNone) {
      reg = regs.size();
      regs.emplace_back();
    }
    RegionBuild& g = regs[reg];
    g.boxes.push_back(k);
    reg_of_box[k] = reg;
    for (const auto& r : roles[k])
      if (std::find(g.roles.begin(), g.roles.end(), r) == g.roles.end()) g.roles.push_back(r);
  }
  for (RegionBuild& g : regs) {
    // The geometry of the region's first R_0 / target box, else its first box.
    auto it = std::find_if(g.boxes.begin(), g.boxes.end(), primary);
    g.region.box = px[it == g.boxes.end() ? g.boxes.front() : *it];
  }
  // Categories (per-region text areas / choices, same id as the box; JSON_MIN: same geometry).
  for (const Item& it : items) {
    if (it.kind != Item::Kind::kCategory) continue;
    std::optional<std::size_t> k;
    if (it.category_geometry) {
      for (std::size_t j = 0; j < boxes.size(); ++j) {
        const Item& b = geometry(j);
        if (keep[j] && std::array<double, 4>{b.x, b.y, b.w, b.h} == *it.category_geometry) {
          k = j;
          break;
        }
      }
      if (!k) {
        warn("JSON_MIN category whose geometry matches no box dropped", std::string(where));
        continue;
      }
    } else {
      const std::size_t* f = index_of.find(it.region);
      if (!f) return fail(it.path() + ".id", "category for region '" + it.region + "', which has no box");
      k = *f;
    }
    std::string cat;
    for (const auto& s : it.text) cat += (cat.empty() ? "" : " ") + trim(s);
    Region& r = regs[reg_of_box[*k]].region;
    if (!r.category.empty() && r.category != cat) warn("two categories for one object; the first is kept", std::string(where));
    else r.category = cat;
  }
  // Texts.
  std::map<std::pair<int, int>, std::string> texts;  // (kind, round) -> text
  for (const Item& it : items) {
    if (it.kind != Item::Kind::kText) continue;
    std::string joined;
    std::size_t parts = 0;
    for (const auto& s : it.text) {
      std::string t = trim(s);
      if (t.empty()) continue;
      joined += (joined.empty() ? "" : " ") + t;
      ++parts;
    }
    if (parts > 1) warn("text area with several entries joined with spaces", std::string(where));
    std::string& dst = texts[{static_cast<int>(it.role.kind), it.role.round}];
    if (!dst.empty() && !joined.empty()) {
      warn("text area submitted twice; entries joined with spaces", std::string(where));
      dst += " " + joined;
    } else if (!joined.empty()) {
      dst = joined;
    }
  }
  auto text_of = [&](TextRole::Kind kind, int round) -> std::string {
    auto it = texts.find({static_cast<int>(kind), round});
    return it == texts.end() ? std::string() : it->second;
  };
  auto label_name = [&](BoxRole role) {
    for (const auto& [l, rs] : mapping.labels)
      if (std::find(rs.begin(), rs.end(), role) != rs.end()) return "'" + l + "'";
    return to_string(role);
  };
  // The dialogue.
  for (const RegionBuild& g : regs) rec.regions.push_back(g.region);
  std::vector<int> targets;
  int max_round = 0;
  for (std::size_t i = 0; i < regs.size(); ++i)
    for (const auto& r : regs[i].roles) {
      if (r.kind == BoxRole::Kind::kTarget) targets.push_back(static_cast<int>(i));
      if (r.kind == BoxRole::Kind::kCandidate && r.round == 0) rec.candidates.push_back(static_cast<int>(i));
      max_round = std::max(max_round, r.round);
    }
  for (const auto& [k, v] : texts) max_round = std::max(max_round, k.second);
  if (targets.size() > 1)
    return fail(std::string(where), std::to_string(targets.size()) + " target boxes (label " +
                                        label_name({BoxRole::Kind::kTarget, 0}) + "); a dialogue has one target");
  rec.utterance = text_of(TextRole::Kind::kUtterance, 0);
  if (rec.utterance.empty()) return skip("incomplete: no utterance (" + mapping.text_control_for({}) + ")");
  if (targets.empty()) return skip("incomplete: no target box (label " + label_name({BoxRole::Kind::kTarget, 0}) + ")");
  if (rec.candidates.empty()) return skip("incomplete: no R_0 boxes (label " + label_name({BoxRole::Kind::kCandidate, 0}) + ")");
  rec.target = targets[0];
  for (int n = 1; n <= max_round; ++n) {
    Round round;
    std::vector<int> asks;
    for (std::size_t i = 0; i < regs.size(); ++i)
      for (const auto& r : regs[i].roles) {
        if (r.round != n) continue;
        if (r.kind == BoxRole::Kind::kAsk) asks.push_back(static_cast<int>(i));
        if (r.kind == BoxRole::Kind::kCandidate) round.candidates.push_back(static_cast<int>(i));
      }
    if (asks.size() > 1)
      return fail(std::string(where), "round " + std::to_string(n) + ": " + std::to_string(asks.size()) +
                                          " questioner boxes (label " + label_name({BoxRole::Kind::kAsk, n}) + ")");
    round.question = text_of(TextRole::Kind::kQuestion, n);
    round.answer = text_of(TextRole::Kind::kAnswer, n);
    std::string missing;
    auto need = [&](bool ok, const std::string& what) {
      if (!ok) missing += (missing.empty() ? "" : ", ") + what;
    };
    need(!asks.empty(), "questioner box " + label_name({BoxRole::Kind::kAsk, n}));
    need(!round.question.empty(), "question (" + mapping.text_control_for({TextRole::Kind::kQuestion, n}) + ")");
    need(!round.answer.empty(), "answer (" + mapping.text_control_for({TextRole::Kind::kAnswer, n}) + ")");
    need(!round.candidates.empty(), "R_" + std::to_string(n) + " boxes " + label_name({BoxRole::Kind::kCandidate, n}));
    if (!missing.empty()) return skip("incomplete: round " + std::to_string(n) + " has no " + missing);
    round.ask = asks[0];
    rec.rounds.push_back(std::move(round));
  }
  // Identity and provenance.
  if (context.record_id && !context.record_id->empty()) {
    rec.id = context.several ? std::string(*context.record_id) + "-" + ann.id : std::string(*context.record_id);
  } else {
    rec.id = "ls-" + std::string(context.task_id) +
             (context.several ? "-" + std::string(ann.prediction ? "p" : "a") + ann.id : "");
  }
  rec.split = options.split;
  if (context.split) {
    auto s = parse_split(*context.split);
    if (!s) return fail(std::string(where) + ": data." + mapping.split_key, s.error().message);
    rec.split = *s;
  }
  rec.source.emplace_back("tool", std::string("labelstudio"));
  if (context.task_number) rec.source.emplace_back("task", *context.task_number);
  else rec.source.emplace_back("task", std::string(context.task_id));
  if (!ann.id.empty()) rec.source.emplace_back(ann.prediction ? "prediction" : "annotation", ann.id);
  if (ann.annotator) rec.source.emplace_back("annotator", *ann.annotator);
  if (auto s = check_record_references(rec); !s) return fail(std::string(where) + ": " + s.error().field, s.error().message);
  out.record = std::move(rec);
  out.check_size = check;
  return out;
}

}  // namespace imdial::converters::ls
