#include "imdial/validators/validate.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/img_hash.hpp>

#include "imdial/eval/score.h"
#include "imdial/formats/box.h"
#include "imdial/formats/image.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/formats/labelstudio_reference.h"
#include "imdial/formats/media_paths.h"

namespace imdial::validators {
namespace {

const Rule& rule(std::string_view id) {
  const Rule* r = find_rule(id);
  if (!r) std::abort();  // a typo in this file: the catalogue is fixed at compile time
  return *r;
}

// The catalogue rows this file reports, looked up once.
struct Rules {
  const Rule& schema = rule("schema");
  const Rule& duplicate_id = rule("duplicate-id");
  const Rule& index_range = rule("index-range");
  const Rule& box_order = rule("box-order");
  const Rule& box_outside = rule("box-outside-image");
  const Rule& box_small = rule("box-too-small");
  const Rule& utterance_empty = rule("utterance-empty");
  const Rule& question_empty = rule("question-empty");
  const Rule& answer_empty = rule("answer-empty");
  const Rule& target_not_final = rule("target-not-final");
  const Rule& target_unreachable = rule("target-unreachable");
  const Rule& ask_not_candidate = rule("ask-not-candidate");
  const Rule& answer_polarity = rule("answer-polarity");
  const Rule& names_category = rule("names-category");
  const Rule& category_missing = rule("target-category-missing");
  const Rule& category_not_in_list = rule("category-not-in-list");
  const Rule& duplicate_region = rule("duplicate-region");
  const Rule& image_missing = rule("image-missing");
  const Rule& image_sha256 = rule("image-sha256");
  const Rule& image_size = rule("image-size");
  const Rule& split_leak = rule("split-image-leak");
  const Rule& near_duplicate = rule("split-near-duplicate");
  const Rule& unseen_in_train = rule("unseen-category-in-train");
};

std::string fmt_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string list_indices(const std::vector<int>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

// "record 'ID': MESSAGE" -> "MESSAGE" (a finding names its record already).
std::string without_record_prefix(const std::string& message, const std::string& id) {
  const std::string prefix = "record '" + id + "': ";
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
}

bool is_blank(const std::string& s) { return s.find_first_not_of(" \t\r\n") == std::string::npos; }

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

std::string quote_text(std::string_view text, std::size_t max = 60) {
  std::string s(text.substr(0, max));
  if (text.size() > max) s += "...";
  return "\"" + s + "\"";
}

struct Entry {
  std::uint32_t file;
  std::int64_t line;
  std::size_t rule_index;
  Finding finding;
};

class Checker {
 public:
  Checker(const Dataset& d, const Lexicon& lex, const ValidateOptions& o, const RuleSelection& sel)
      : d_(d), lex_(lex), o_(o), sel_(sel) {}

  ValidationReport run();

 private:
  bool on(const Rule& r) const { return sel_.on(r); }
  void add(const Rule& r, std::size_t record, std::string field, std::string message);
  std::string where(std::size_t record) const {
    return d_.file_of(record).string() + ":" + std::to_string(d_.where[record].line);
  }
  void check_record(std::size_t i);
  void check_ids();
  void check_images();
  void check_splits();

  const Dataset& d_;
  const Lexicon& lex_;
  const ValidateOptions& o_;
  const RuleSelection& sel_;
  const Rules R;
  std::vector<Entry> entries_;
  // With --images: what each record's image file turned out to be (nullopt = unreadable).
  std::vector<std::optional<ImageInfo>> image_of_;
  std::vector<std::filesystem::path> image_path_;
};

void Checker::add(const Rule& r, std::size_t record, std::string field, std::string message) {
  if (!on(r)) return;
  Finding f;
  f.rule = &r;
  f.file = d_.file_of(record).string();
  f.line = d_.where[record].line;
  f.record = d_.records[record].id;
  f.field = std::move(field);
  f.message = std::move(message);
  entries_.push_back({d_.where[record].file, f.line, static_cast<std::size_t>(&r - rules().data()), std::move(f)});
}

void Checker::check_record(std::size_t i) {
  const Record& r = d_.records[i];
  const int n = static_cast<int>(r.regions.size());
  auto in_range = [&](int k) { return k >= 0 && k < n; };
  const std::string of_n = " (" + std::to_string(n) + " regions)";

  // index-range
  if (on(R.index_range)) {
    for (std::size_t k = 0; k < r.candidates.size(); ++k)
      if (!in_range(r.candidates[k]))
        add(R.index_range, i, index_path("candidates", k), "region " + std::to_string(r.candidates[k]) + " does not exist" + of_n);
    for (std::size_t t = 0; t < r.rounds.size(); ++t) {
      const Round& rd = r.rounds[t];
      const std::string base = index_path("rounds", t);
      if (!in_range(rd.ask)) add(R.index_range, i, base + ".ask", "region " + std::to_string(rd.ask) + " does not exist" + of_n);
      for (std::size_t k = 0; k < rd.candidates.size(); ++k)
        if (!in_range(rd.candidates[k]))
          add(R.index_range, i, index_path(base + ".candidates", k),
              "region " + std::to_string(rd.candidates[k]) + " does not exist" + of_n);
    }
    if (!in_range(r.target)) add(R.index_range, i, "target", "region " + std::to_string(r.target) + " does not exist" + of_n);
  }

  // Boxes.
  const Size size = r.image.size();
  for (int k = 0; k < n; ++k) {
    const Box& b = r.regions[k].box;
    const std::string field = index_path("regions", k) + ".box";
    if (!b.proper()) {
      add(R.box_order, i, field, "box " + to_string(b) + " has x1 >= x2 or y1 >= y2");
    } else if (b.width() < o_.min_box_side || b.height() < o_.min_box_side) {
      add(R.box_small, i, field,
          "box " + to_string(b) + " is " + fmt_number(b.width()) + " x " + fmt_number(b.height()) + " px, under the minimum " +
              fmt_number(o_.min_box_side) + " px");
    }
    if (b.x1 < 0 || b.y1 < 0 || b.x2 > size.width || b.y2 > size.height || b.x2 < 0 || b.y2 < 0 || b.x1 > size.width ||
        b.y1 > size.height)
      add(R.box_outside, i, field,
          "box " + to_string(b) + " reaches outside the " + std::to_string(size.width) + "x" + std::to_string(size.height) +
              " image");
  }

  // Texts.
  if (is_blank(r.utterance)) add(R.utterance_empty, i, "utterance", "empty");
  for (std::size_t t = 0; t < r.rounds.size(); ++t) {
    if (is_blank(r.rounds[t].question)) add(R.question_empty, i, index_path("rounds", t) + ".question", "empty");
    if (is_blank(r.rounds[t].answer)) add(R.answer_empty, i, index_path("rounds", t) + ".answer", "empty");
  }

  const bool target_ok = in_range(r.target);
  const std::vector<int>& final_set = r.final_candidates();
  const std::string final_field =
      r.rounds.empty() ? std::string("candidates") : index_path("rounds", r.rounds.size() - 1) + ".candidates";

  // target-not-final
  if (target_ok && !contains(final_set, r.target))
    add(R.target_not_final, i, final_field,
        "target regions[" + std::to_string(r.target) + "] is not in R_" + std::to_string(r.rounds.size()) + " " +
            list_indices(final_set));

  // target-unreachable: no candidate of any set hits r* at the threshold.
  if (target_ok && on(R.target_unreachable)) {
    const Box& truth = r.regions[r.target].box;
    bool hit = false;
    auto scan = [&](const std::vector<int>& set) {
      for (int k : set)
        if (in_range(k) && eval::is_hit(r.regions[k].box, truth, o_.reachable_iou)) hit = true;
    };
    scan(r.candidates);
    for (const Round& rd : r.rounds) scan(rd.candidates);
    if (!hit)
      add(R.target_unreachable, i, "target",
          "no candidate in R_0..R_" + std::to_string(r.rounds.size()) + " has IoU >= " + fmt_number(o_.reachable_iou) +
              " with r* (regions[" + std::to_string(r.target) + "])");
  }

  // ask-not-candidate: r^q_n among R_0 .. R_(n-1).
  if (on(R.ask_not_candidate)) {
    std::vector<int> seen = r.candidates;
    for (std::size_t t = 0; t < r.rounds.size(); ++t) {
      const Round& rd = r.rounds[t];
      if (in_range(rd.ask) && !contains(seen, rd.ask))
        add(R.ask_not_candidate, i, index_path("rounds", t) + ".ask",
            "asked region " + std::to_string(rd.ask) + " is not among the candidates before round " + std::to_string(t + 1) +
                " " + list_indices(seen));
      seen.insert(seen.end(), rd.candidates.begin(), rd.candidates.end());
    }
  }

  // answer-polarity
  if (target_ok && on(R.answer_polarity)) {
    for (std::size_t t = 0; t < r.rounds.size(); ++t) {
      const Round& rd = r.rounds[t];
      if (!in_range(rd.ask) || is_blank(rd.answer)) continue;
      const Polarity p = lex_.polarity(rd.answer);
      if (p == Polarity::kNone) continue;
      const double v = iou(r.regions[rd.ask].box, r.regions[r.target].box);
      const bool says_target = v >= o_.polarity_iou;
      if ((p == Polarity::kYes) != says_target)
        add(R.answer_polarity, i, index_path("rounds", t) + ".answer",
            std::string(p == Polarity::kYes ? "yes-like" : "no-like") + " answer " + quote_text(rd.answer) + " but r^q (regions[" +
                std::to_string(rd.ask) + "]) has IoU " + fmt_number(v) + (says_target ? " >= " : " < ") +
                fmt_number(o_.polarity_iou) + " with r* (regions[" + std::to_string(r.target) + "])");
    }
  }

  // names-category and target-category-missing
  if (target_ok) {
    const std::string& category = r.regions[r.target].category;
    if (category_key(category).empty()) {
      add(R.category_missing, i, index_path("regions", r.target) + ".category",
          "the target regions[" + std::to_string(r.target) + "] has no category");
    } else if (on(R.names_category)) {
      const std::string name = lex_.find_category_name(normalise_words(r.utterance), category);
      if (!name.empty())
        add(R.names_category, i, "utterance",
            quote_text(r.utterance) + " names the target's category '" + category + "' (as \"" + name + "\")");
    }
  }

  // category-not-in-list: only with a list (--categories).
  if (o_.categories && on(R.category_not_in_list))
    for (std::size_t k = 0; k < r.regions.size(); ++k) {
      const std::string& c = r.regions[k].category;
      if (!c.empty() && !o_.categories->canonical(c))
        add(R.category_not_in_list, i, index_path("regions", k) + ".category",
            "'" + c + "' is not in " + o_.categories->file());
    }

  // duplicate-region, once per pair of regions in a record.
  if (on(R.duplicate_region)) {
    std::set<std::pair<int, int>> reported;
    auto scan = [&](const std::vector<int>& set, const std::string& field) {
      for (std::size_t a = 0; a < set.size(); ++a)
        for (std::size_t b = a + 1; b < set.size(); ++b) {
          const int x = std::min(set[a], set[b]), y = std::max(set[a], set[b]);
          if (!in_range(x) || !in_range(y) || reported.count({x, y})) continue;
          if (x == y) {
            reported.insert({x, y});
            add(R.duplicate_region, i, field, "region " + std::to_string(x) + " is listed twice");
            continue;
          }
          const double v = iou(r.regions[x].box, r.regions[y].box);
          if (v > o_.duplicate_iou) {
            reported.insert({x, y});
            add(R.duplicate_region, i, field,
                "regions[" + std::to_string(x) + "] and regions[" + std::to_string(y) + "] have IoU " + fmt_number(v) + " > " +
                    fmt_number(o_.duplicate_iou));
          }
        }
    };
    scan(r.candidates, "candidates");
    for (std::size_t t = 0; t < r.rounds.size(); ++t) scan(r.rounds[t].candidates, index_path("rounds", t) + ".candidates");
  }
}

void Checker::check_ids() {
  if (!on(R.duplicate_id)) return;
  std::unordered_map<std::string_view, std::size_t> first;
  first.reserve(d_.records.size());
  for (std::size_t i = 0; i < d_.records.size(); ++i) {
    auto [it, fresh] = first.emplace(d_.records[i].id, i);
    if (!fresh) add(R.duplicate_id, i, "id", "id '" + d_.records[i].id + "' is already used at " + where(it->second));
  }
}

void Checker::check_images() {
  image_of_.assign(d_.records.size(), std::nullopt);
  image_path_.resize(d_.records.size());
  if (!o_.images) return;
  std::map<std::filesystem::path, Result<ImageInfo>> cache;
  for (std::size_t i = 0; i < d_.records.size(); ++i) {
    const Record& r = d_.records[i];
    const auto path = real_path(image_path(d_.file_of(i), r.image.file, o_.roots));
    image_path_[i] = path;
    auto it = cache.find(path);
    if (it == cache.end()) it = cache.emplace(path, read_image_info(path)).first;
    const Result<ImageInfo>& info = it->second;
    if (!info) {
      // A Label Studio reference (ingested with --no-images) says so, in check_image_file's words.
      auto local = check_image_file(d_.file_of(i), r, o_.roots);
      add(R.image_missing, i, "image.file",
          !local && is_labelstudio_reference(r.image.file) ? without_record_prefix(local.error().message, r.id)
                                                           : path.string() + ": " + info.error().message);
      continue;
    }
    image_of_[i] = *info;
    if (!r.image.sha256.empty() && r.image.sha256 != info->sha256)
      add(R.image_sha256, i, "image.sha256", "the file " + path.string() + " has sha256 " + info->sha256);
    if (info->size != r.image.size())
      add(R.image_size, i, "image.width",
          "the file is " + std::to_string(info->size.width) + "x" + std::to_string(info->size.height) + ", the record says " +
              std::to_string(r.image.width) + "x" + std::to_string(r.image.height));
  }
}

void Checker::check_splits() {
  // split-image-leak. With --images the real hash is the key (a record without a recorded
  // hash still meets its copies); otherwise image_key.
  std::vector<std::string> keys(d_.records.size());
  for (std::size_t i = 0; i < d_.records.size(); ++i)
    keys[i] = image_of_[i] ? "sha256:" + image_of_[i]->sha256 : image_key(d_.records[i], d_.file_of(i), o_.roots);
  if (on(R.split_leak)) {
    std::unordered_map<std::string, std::size_t> first;  // key -> first record with a split
    for (std::size_t i = 0; i < d_.records.size(); ++i) {
      const Split s = d_.records[i].split;
      if (s == Split::kUnassigned) continue;
      auto [it, fresh] = first.emplace(keys[i], i);
      if (!fresh && d_.records[it->second].split != s)
        add(R.split_leak, i, "image",
            "image " + d_.records[i].image.file + " (" + std::string(to_string(s)) + ") is also in split " +
                std::string(to_string(d_.records[it->second].split)) + " (record '" + d_.records[it->second].id + "' at " +
                where(it->second) + ")");
    }
  }

  // split-near-duplicate: pHash of every distinct image, compared across splits.
  if (o_.images && on(R.near_duplicate)) {
    struct Img {
      std::string key;
      std::filesystem::path path;
      cv::Mat hash;
      std::map<Split, std::size_t> first;  // split -> first record
    };
    std::vector<Img> imgs;
    std::unordered_map<std::string, std::size_t> index;
    auto phash = cv::img_hash::PHash::create();
    for (std::size_t i = 0; i < d_.records.size(); ++i) {
      if (!image_of_[i] || d_.records[i].split == Split::kUnassigned) continue;
      auto [it, fresh] = index.emplace(keys[i], imgs.size());
      if (fresh) {
        Img img{keys[i], image_path_[i], {}, {}};
        cv::Mat m;
        try {
          m = image_codecs::imread(image_path_[i].string(), cv::IMREAD_GRAYSCALE);
          if (!m.empty()) phash->compute(m, img.hash);
        } catch (const cv::Exception&) {
          img.hash.release();
        }
        imgs.push_back(std::move(img));
      }
      imgs[it->second].first.emplace(d_.records[i].split, i);
    }
    for (std::size_t b = 0; b < imgs.size(); ++b) {
      if (imgs[b].hash.empty()) continue;
      for (std::size_t a = 0; a < b; ++a) {
        if (imgs[a].hash.empty()) continue;
        const int dist = static_cast<int>(phash->compare(imgs[a].hash, imgs[b].hash));
        if (dist > o_.phash_max_distance) continue;
        // Report the first record of b in a split that a does not share with it.
        for (const auto& [sb, rb] : imgs[b].first) {
          // sb by copy: clang 14 (the fuzz build) cannot capture a structured binding.
          auto other = std::find_if(imgs[a].first.begin(), imgs[a].first.end(), [&, sb = sb](const auto& e) { return e.first != sb; });
          if (other == imgs[a].first.end()) continue;
          add(R.near_duplicate, rb, "image.file",
              imgs[b].path.string() + " (" + std::string(to_string(sb)) + ") looks like " + imgs[a].path.string() + " (" +
                  std::string(to_string(other->first)) + ", record '" + d_.records[other->second].id +
                  "'): pHash distance " + std::to_string(dist));
          break;
        }
      }
    }
  }

  // unseen-category-in-train: categories of every region of train.
  if (on(R.unseen_in_train)) {
    std::unordered_map<std::string, std::size_t> train;
    for (std::size_t i = 0; i < d_.records.size(); ++i) {
      if (d_.records[i].split != Split::kTrain) continue;
      for (const Region& g : d_.records[i].regions)
        if (auto k = category_key(g.category); !k.empty()) train.emplace(std::move(k), i);
    }
    for (std::size_t i = 0; i < d_.records.size(); ++i) {
      const Record& r = d_.records[i];
      if (r.split != Split::kTestUnseen || r.target < 0 || r.target >= static_cast<int>(r.regions.size())) continue;
      const std::string k = category_key(r.regions[r.target].category);
      if (k.empty()) continue;
      if (auto it = train.find(k); it != train.end())
        add(R.unseen_in_train, i, index_path("regions", r.target) + ".category",
            "target category '" + r.regions[r.target].category + "' occurs in train (record '" + d_.records[it->second].id +
                "' at " + where(it->second) + ")");
    }
  }
}

ValidationReport Checker::run() {
  ValidationReport rep;
  rep.files = d_.files;
  rep.records = d_.records.size();
  rep.unparsed = d_.read_errors.size();
  for (const Rule& r : rules()) rep.rules_run += on(r) ? 1 : 0;

  if (on(R.schema)) {
    for (const Error& e : d_.read_errors) {
      Finding f;
      f.rule = &R.schema;
      f.file = e.file;
      f.line = e.line;
      f.field = e.field;
      f.message = e.message;
      auto fi = std::find_if(d_.files.begin(), d_.files.end(), [&](const auto& p) { return p.string() == e.file; });
      entries_.push_back({static_cast<std::uint32_t>(fi - d_.files.begin()), e.line, 0, std::move(f)});
    }
  }
  check_ids();
  for (std::size_t i = 0; i < d_.records.size(); ++i) check_record(i);
  check_images();
  check_splits();

  std::stable_sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) {
    if (a.file != b.file) return a.file < b.file;
    if (a.line != b.line) return a.line < b.line;
    return a.rule_index < b.rule_index;
  });
  rep.findings.reserve(entries_.size());
  for (auto& e : entries_) {
    (e.finding.severity() == Severity::kError ? rep.errors : rep.warnings)++;
    rep.findings.push_back(std::move(e.finding));
  }
  return rep;
}

}  // namespace

Status ValidateOptions::check() const {
  if (inputs.empty()) return make_error("no dataset file given", "DATASET");
  if (!(min_box_side >= 0)) return make_error("must be >= 0", "--min-box");
  if (!(duplicate_iou > 0 && duplicate_iou <= 1)) return make_error("must be in (0, 1]", "duplicate_iou");
  if (!(polarity_iou > 0 && polarity_iou <= 1)) return make_error("must be in (0, 1]", "polarity_iou");
  if (!(reachable_iou > 0 && reachable_iou <= 1)) return make_error("must be in (0, 1]", "reachable_iou");
  if (phash_max_distance < 0 || phash_max_distance > 64) return make_error("must be in 0..64", "--phash-distance");
  return {};
}

ExitCode ValidationReport::exit_code(bool strict) const {
  return errors > 0 || (strict && warnings > 0) ? ExitCode::kFindings : ExitCode::kOk;
}

ValidationReport validate_dataset(const Dataset& dataset, const Lexicon& lexicon, const ValidateOptions& options,
                                  const RuleSelection& selection) {
  return Checker(dataset, lexicon, options, selection).run();
}

Result<ValidationReport> validate(const ValidateOptions& options) {
  if (auto s = options.check(); !s) return s.error();
  ReadOptions read;
  read.check_references = false;
  read.check_unique_ids = false;
  auto dataset = load_dataset(options.inputs, read);
  if (!dataset) return dataset.error();
  return validate_loaded(*dataset, options);
}

Result<ValidationReport> validate_records(const std::vector<Record>& records, const std::filesystem::path& file,
                                          const ValidateOptions& options) {
  Dataset d;
  d.files.push_back(file);
  d.records = records;
  for (std::size_t i = 0; i < records.size(); ++i) d.where.push_back({0, static_cast<std::int64_t>(i) + 1});
  return validate_loaded(d, options);
}

Result<ValidationReport> validate_loaded(const Dataset& dataset, const ValidateOptions& options_in) {
  ValidateOptions options = options_in;
  if (!options.categories_file.empty() && !options.categories) {
    auto list = CategoryList::load(options.categories_file);
    if (!list) return list.error();
    options.categories = std::make_shared<const CategoryList>(std::move(*list));
  }
  auto selection = select_rules({options.only, options.skip, options.images});
  if (!selection) return selection.error();
  // Asked for by name, a rule that has nothing to check against is a usage error, not "clean".
  if (!options.categories && std::find(options.only.begin(), options.only.end(), "category-not-in-list") != options.only.end())
    return make_error("rule 'category-not-in-list' checks the categories against a list: add --categories FILE", "--only");
  Lexicon lexicon;
  if (selection->on(*find_rule("answer-polarity")) || selection->on(*find_rule("names-category"))) {
    auto lex = load_lexicon(options.data_dir);
    if (!lex) return lex.error();
    lexicon = std::move(*lex);
  }
  ValidationReport report = validate_dataset(dataset, lexicon, options, *selection);
  if (!options.selection.active()) return report;
  // The findings of the selected records, located as the findings are (file, line).
  const std::filesystem::path first = dataset.files.empty() ? std::filesystem::path() : dataset.files.front();
  // A --where on findings asks about this run's findings (its options: --categories, --min-box, ...).
  std::map<std::pair<std::uint32_t, std::int64_t>, std::size_t> position;
  for (std::size_t i = 0; i < dataset.records.size(); ++i) position[{dataset.where[i].file, dataset.where[i].line}] = i;
  std::map<std::string, std::uint32_t> file_index;
  for (std::uint32_t f = 0; f < dataset.files.size(); ++f) file_index[dataset.files[f].string()] = f;
  std::vector<std::vector<std::string>> found(dataset.records.size());
  for (const Finding& f : report.findings) {
    auto fi = file_index.find(f.file);
    if (fi == file_index.end()) continue;
    if (auto p = position.find({fi->second, f.line}); p != position.end()) found[p->second].emplace_back(f.rule->id);
  }
  auto kept = select_records(options.selection, dataset.records, first, options.data_dir, &found);
  if (!kept) return kept.error();
  if (kept->empty())
    return file_error(first.string(), "the selection (--where / --ids) keeps none of its " +
                                          std::to_string(dataset.records.size()) + " records");
  std::set<std::pair<std::string, std::int64_t>> places;
  for (std::size_t i : *kept) places.emplace(dataset.file_of(i).string(), dataset.where[i].line);
  std::vector<Finding> findings;
  report.errors = report.warnings = 0;
  for (Finding& f : report.findings) {
    if (!f.record.empty() && !places.count({f.file, f.line})) continue;
    (f.severity() == Severity::kError ? report.errors : report.warnings) += 1;
    findings.push_back(std::move(f));
  }
  report.findings = std::move(findings);
  report.records = kept->size();
  return report;
}

std::string format_report_text(const ValidationReport& rep) {
  std::string out;
  for (const Finding& f : rep.findings) out += f.str() + '\n';
  out += std::to_string(rep.records) + (rep.records == 1 ? " record" : " records");
  if (rep.unparsed) out += " (+" + std::to_string(rep.unparsed) + " lines not parsed)";
  out += " in " + std::to_string(rep.files.size()) + (rep.files.size() == 1 ? " file, " : " files, ");
  out += std::to_string(rep.rules_run) + " rules: ";
  if (rep.findings.empty()) {
    out += "clean\n";
  } else {
    out += std::to_string(rep.errors) + (rep.errors == 1 ? " error, " : " errors, ") + std::to_string(rep.warnings) +
           (rep.warnings == 1 ? " warning\n" : " warnings\n");
  }
  return out;
}

std::string format_report_json(const ValidationReport& rep) {
  JsonWriter w;
  w.begin_object();
  w.key("files").begin_array();
  for (const auto& f : rep.files) w.value(f.string());
  w.end_array();
  w.key("records").value(static_cast<std::int64_t>(rep.records));
  w.key("unparsed").value(static_cast<std::int64_t>(rep.unparsed));
  w.key("rules").value(static_cast<std::int64_t>(rep.rules_run));
  w.key("errors").value(static_cast<std::int64_t>(rep.errors));
  w.key("warnings").value(static_cast<std::int64_t>(rep.warnings));
  w.key("findings").begin_array();
  for (const Finding& f : rep.findings) {
    w.begin_object();
    w.key("rule").value(f.rule->id).key("severity").value(to_string(f.severity()));
    w.key("file").value(f.file).key("line").value(static_cast<std::int64_t>(f.line));
    w.key("record").value(f.record).key("field").value(f.field);
    w.key("message").value(f.message).key("hint").value(f.rule->hint);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return w.take();
}

}  // namespace imdial::validators
