#include "imdial/validators/split.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <unordered_map>

#include <simdjson.h>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/hash.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/json.h"
#include "imdial/formats/text.h"
#include "imdial/validators/dataset.h"
#include "imdial/validators/lexicon.h"
#include "imdial/validators/validate.h"

namespace imdial::validators {
namespace {

template <class T>
void shuffle(std::vector<T>& v, std::mt19937_64& rng) {
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[uniform_below(rng, i)]);
}

struct Group {
  std::string key;
  std::vector<std::size_t> records;
  std::string stratum;  // most frequent target category key
  bool unseen = false;  // every target is held out
  bool tainted = false; // shows a held-out category otherwise
  bool cluttered = false;
  Split split = Split::kUnassigned;
};

std::string output_name(Split s) { return std::string(to_string(s)) + ".imdial.jsonl"; }

// A referenced file as seen from the output folder: absolute paths stay, relative ones are
// re-based so the split files find the same images.
std::string rebase(const std::filesystem::path& input, const std::filesystem::path& out_dir, const std::string& ref) {
  if (ref.empty() || std::filesystem::path(ref).is_absolute()) return ref;
  return path_from(out_dir, resolve_relative(input, ref));
}

Result<std::vector<std::string>> read_category_file(const std::filesystem::path& path) {
  auto text = read_input(path, "a category list");
  if (!text) return text.error();
  std::vector<std::string> out;
  std::istringstream in{std::string(without_bom(*text))};
  std::string line;
  while (std::getline(in, line)) {
    if (auto k = category_key(line.substr(0, line.find('#'))); !k.empty()) out.push_back(k);
  }
  return out;
}

constexpr std::array<Split, 3> kPool = {Split::kTrain, Split::kVal, Split::kTestSeen};

}  // namespace

std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  // Rejects the lowest (2^64 mod n) values so every residue is equally likely.
  const std::uint64_t threshold = (0 - n) % n;
  for (;;) {
    const std::uint64_t r = rng();
    if (r >= threshold) return r % n;
  }
}

Status SplitOptions::check() const {
  if (input.empty()) return make_error("no dataset file given", "DATASET");
  if (output_dir.empty()) return make_error("missing", "-o");
  if (!(val >= 0 && val < 1)) return make_error("must be in [0, 1)", "--val");
  if (!(test_seen >= 0 && test_seen < 1)) return make_error("must be in [0, 1)", "--test-seen");
  if (!(val + test_seen < 1)) return make_error("--val + --test-seen must leave some train (< 1)", "--test-seen");
  if (!(unseen_fraction >= 0 && unseen_fraction < 1)) return make_error("must be in [0, 1)", "--unseen-fraction");
  if (!unseen_categories_file.empty() && unseen_fraction > 0)
    return make_error("give --unseen-categories or --unseen-fraction, not both", "--unseen-fraction");
  return {};
}

Result<SplitReport> split_dataset(const SplitOptions& o) {
  if (auto s = o.check(); !s) return s.error();
  auto loaded = load_dataset({o.input}, ReadOptions{});
  if (!loaded) return loaded.error();
  Dataset& in = *loaded;
  if (!in.read_errors.empty()) {
    Error e = in.read_errors.front();
    if (in.read_errors.size() > 1)
      e.message += " (and " + std::to_string(in.read_errors.size() - 1) + " more bad lines: imdial validate lists them)";
    return e;
  }
  auto input_hash = sha256_file(o.input);
  if (!input_hash) return input_hash.error();

  std::mt19937_64 rng(o.seed);
  const std::size_t n = in.records.size();
  auto target_category = [&](std::size_t i) {
    const Record& r = in.records[i];
    return category_key(r.regions[r.target].category);
  };

  // Held-out categories.
  std::set<std::string> all_targets;
  for (std::size_t i = 0; i < n; ++i)
    if (auto k = target_category(i); !k.empty()) all_targets.insert(k);
  std::set<std::string> unseen;
  if (!o.unseen_categories_file.empty()) {
    auto cats = read_category_file(o.unseen_categories_file);
    if (!cats) return cats.error();
    for (const auto& c : *cats) {
      if (!all_targets.count(c)) {
        Error e = make_error("category '" + c + "' is no target category of " + o.input.string());
        e.file = o.unseen_categories_file.string();
        return e;
      }
      unseen.insert(c);
    }
  } else if (o.unseen_fraction > 0 && all_targets.size() > 1) {
    std::vector<std::string> cats(all_targets.begin(), all_targets.end());
    shuffle(cats, rng);
    auto k = static_cast<std::size_t>(std::llround(o.unseen_fraction * static_cast<double>(cats.size())));
    k = std::clamp<std::size_t>(k, 1, cats.size() - 1);
    unseen.insert(cats.begin(), cats.begin() + static_cast<std::ptrdiff_t>(k));
  }

  // Groups by image, in key order (independent of the input's order).
  std::map<std::string, Group> by_key;
  for (std::size_t i = 0; i < n; ++i) {
    auto key = image_key(in.records[i], o.input);
    Group& g = by_key[key];
    g.key = key;
    g.records.push_back(i);
  }
  std::vector<Group> groups;
  groups.reserve(by_key.size());
  for (auto& [k, g] : by_key) {
    std::map<std::string, std::size_t> counts;
    bool all_unseen = true, any_unseen_region = false;
    for (std::size_t i : g.records) {
      const Record& r = in.records[i];
      const std::string t = target_category(i);
      counts[t]++;
      if (!unseen.count(t)) all_unseen = false;
      for (const Region& reg : r.regions)
        if (unseen.count(category_key(reg.category))) any_unseen_region = true;
      if (r.split == Split::kTestCluttered) g.cluttered = true;
    }
    std::size_t best = 0;
    for (const auto& [c, m] : counts)
      if (m > best) {  // ties: the smallest name (map order)
        best = m;
        g.stratum = c;
      }
    g.unseen = !g.cluttered && all_unseen;
    g.tainted = !g.cluttered && !g.unseen && any_unseen_region;
    groups.push_back(std::move(g));
  }

  // Allocation: strata in a shuffled order, groups shuffled within each; each group goes where
  // the record deficit (stratum share + overall share) is largest.
  const std::array<double, 3> share = {1 - o.val - o.test_seen, o.val, o.test_seen};
  std::map<std::string, std::vector<std::size_t>> strata;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].cluttered) groups[g].split = Split::kTestCluttered;
    else if (groups[g].unseen) groups[g].split = Split::kTestUnseen;
    else strata[groups[g].stratum].push_back(g);
  }
  std::vector<std::string> order;
  for (const auto& [s, v] : strata) order.push_back(s);
  shuffle(order, rng);
  std::array<double, 3> global{};
  double global_total = 0;
  for (const auto& s : order) {
    std::vector<std::size_t> members = strata[s];
    shuffle(members, rng);
    double total = 0;
    for (std::size_t g : members) total += static_cast<double>(groups[g].records.size());
    std::array<double, 3> local{};
    for (std::size_t g : members) {
      const double size = static_cast<double>(groups[g].records.size());
      int best = -1;
      double best_score = 0;
      for (int k = 0; k < 3; ++k) {
        if (share[k] <= 0 || (k == 0 && groups[g].tainted)) continue;
        const double score = (share[k] * total - local[k]) + (share[k] * (global_total + size) - global[k]);
        if (best < 0 || score > best_score) {
          best = k;
          best_score = score;
        }
      }
      if (best < 0) best = 1;  // a tainted image with --val 0 --test-seen 0: val, never train
      groups[g].split = kPool[best];
      local[best] += size;
      global[best] += size;
      global_total += size;
    }
  }

  // The outputs, in Split order, records in input order.
  std::vector<Split> assigned(n);
  for (const Group& g : groups)
    for (std::size_t i : g.records) assigned[i] = g.split;
  const std::array<Split, 5> all = {Split::kTrain, Split::kVal, Split::kTestSeen, Split::kTestUnseen, Split::kTestCluttered};
  SplitReport rep;
  rep.seed = o.seed;
  rep.unseen_categories.assign(unseen.begin(), unseen.end());
  // Held-out targets that share an image with seen ones are kept out of train but cannot be in
  // test-unseen: said, so an empty or small test-unseen is no surprise.
  std::size_t unseen_targets = 0, unseen_elsewhere = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (unseen.count(target_category(i))) {
      ++unseen_targets;
      if (assigned[i] != Split::kTestUnseen && assigned[i] != Split::kTestCluttered) ++unseen_elsewhere;
    }
  if (unseen_elsewhere)
    rep.notes.push_back(plural(unseen_elsewhere, "dialogue") + " of " + std::to_string(unseen_targets) +
                        " with a held-out target share an image with seen targets: kept out of train, in val/test-seen, "
                        "not test-unseen" + (unseen_elsewhere == unseen_targets ? " (test-unseen is empty)" : ""));
  Dataset out;
  std::vector<std::vector<Record>> files;
  for (Split s : all) {
    std::vector<Record> recs;
    std::set<std::string> images;
    SplitPart part;
    part.split = s;
    part.file = o.output_dir / output_name(s);
    for (std::size_t i = 0; i < n; ++i) {
      if (assigned[i] != s) continue;
      Record r = in.records[i];
      r.split = s;
      r.image.file = rebase(o.input, o.output_dir, r.image.file);
      if (r.cloud) r.cloud->file = rebase(o.input, o.output_dir, r.cloud->file);
      images.insert(image_key(in.records[i], o.input));
      part.categories[target_category(i)]++;
      recs.push_back(std::move(r));
    }
    if (recs.empty()) continue;
    part.records = recs.size();
    part.images = images.size();
    LoadedDataset ld;
    for (std::size_t k = 0; k < recs.size(); ++k) ld.lines.push_back(static_cast<std::int64_t>(k + 1));
    ld.records = recs;
    out.add(part.file, std::move(ld));
    files.push_back(std::move(recs));
    rep.parts.push_back(std::move(part));
  }

  // Validate what would be written; error findings stop the split.
  Lexicon lexicon;
  {
    auto lex = load_lexicon(o.data_dir);
    if (!lex) return lex.error();
    lexicon = std::move(*lex);
  }
  auto selection = select_rules({});
  if (!selection) return selection.error();
  ValidateOptions vo;
  vo.inputs.push_back(o.input);
  const ValidationReport check = validate_dataset(out, lexicon, vo, *selection);
  for (const Finding& f : check.findings) (f.severity() == Severity::kError ? rep.findings : rep.warnings).push_back(f);
  if (!rep.findings.empty()) return rep;

  // The split files an earlier split wrote here (its manifest names them).
  std::vector<std::filesystem::path> earlier;
  if (auto old = read_input(o.output_dir / "manifest.json", "a split manifest"); old) {
    simdjson::dom::parser parser;
    simdjson::dom::object splits;
    if (!parser.parse(*old).get_object()["splits"].get(splits))
      for (auto [name, part] : splits) {
        std::string_view file;
        const auto split = parse_split(name);
        // Only split files by their own names: a hand-edited manifest cannot name another file.
        if (!part["file"].get(file) && split && file == output_name(*split)) earlier.push_back(o.output_dir / std::string(file));
      }
  }
  std::error_code ec;
  std::filesystem::create_directories(o.output_dir, ec);
  if (ec) {
    Error e = make_error("cannot create folder: " + ec.message());
    e.file = o.output_dir.string();
    return e;
  }
  for (std::size_t k = 0; k < files.size(); ++k)
    if (auto s = write_imdial_file(rep.parts[k].file, files[k]); !s) return s.error();

  // The manifest, last: its presence means every split file is complete.
  JsonWriter w;
  w.begin_object();
  w.key("imdial_split").value(1);
  w.key("input").value(o.input.string());
  w.key("input_sha256").value(*input_hash);
  if (o.seed <= static_cast<std::uint64_t>(INT64_MAX)) w.key("seed").value(static_cast<std::int64_t>(o.seed));
  else w.key("seed").value(std::to_string(o.seed));  // beyond what JSON readers hold exactly
  w.key("options").begin_object();
  w.key("val").value(o.val).key("test_seen").value(o.test_seen);
  w.key("unseen_fraction").value(o.unseen_fraction);
  w.key("unseen_categories_file").value(o.unseen_categories_file.string());
  w.end_object();
  w.key("unseen_categories").begin_array();
  for (const auto& c : rep.unseen_categories) w.value(c);
  w.end_array();
  w.key("splits").begin_object();
  for (const SplitPart& p : rep.parts) {
    w.key(to_string(p.split)).begin_object();
    w.key("file").value(p.file.filename().string());
    w.key("records").value(static_cast<std::int64_t>(p.records));
    w.key("images").value(static_cast<std::int64_t>(p.images));
    w.key("categories").begin_object();
    for (const auto& [c, m] : p.categories) w.key(c).value(static_cast<std::int64_t>(m));
    w.end_object().end_object();
  }
  w.end_object();
  w.end_object();
  rep.manifest = o.output_dir / "manifest.json";
  if (auto s = write_file_atomically(rep.manifest, w.str() + "\n"); !s) return s.error();
  for (const auto& f : earlier) {
    const bool written = std::any_of(rep.parts.begin(), rep.parts.end(), [&](const SplitPart& p) { return p.file == f; });
    if (!written && std::filesystem::remove(f, ec)) rep.removed.push_back(f);
  }
  return rep;
}

std::string format_split_text(const SplitReport& rep) {
  std::string out;
  if (!rep.written()) {
    for (const Finding& f : rep.findings) out += f.str() + '\n';
    out += "nothing written: the splits would have " + std::to_string(rep.findings.size()) +
           " error findings (imdial validate the input first)\n";
    return out;
  }
  for (const SplitPart& p : rep.parts)
    out += std::string(to_string(p.split)) + ": " + plural(p.records, "record") + ", " + plural(p.images, "image") + ", " +
           plural(p.categories.size(), "category", "categories") + " -> " + p.file.string() + '\n';
  if (!rep.unseen_categories.empty()) {
    out += "held out:";
    for (const auto& c : rep.unseen_categories) out += " '" + c + "'";
    out += '\n';
  }
  for (const auto& f : rep.removed) out += "removed " + f.string() + " (an earlier split's; this one has no such split)\n";
  for (const auto& note : rep.notes) out += "note: " + note + '\n';
  if (!rep.warnings.empty()) out += std::to_string(rep.warnings.size()) + " warnings (imdial validate shows them)\n";
  out += "seed: " + std::to_string(rep.seed) + " (the same input and seed give the same files)\n";
  out += "manifest: " + rep.manifest.string() + '\n';
  return out;
}

std::string format_split_json(const SplitReport& rep) {
  JsonWriter w;
  w.begin_object();
  w.key("written").value(rep.written());
  w.key("manifest").value(rep.manifest.string());
  w.key("notes").begin_array();
  for (const auto& note : rep.notes) w.value(note);
  w.end_array();
  w.key("removed").begin_array();
  for (const auto& f : rep.removed) w.value(f.string());
  w.end_array();
  w.key("splits").begin_array();
  for (const SplitPart& p : rep.parts) {
    w.begin_object().key("split").value(to_string(p.split)).key("file").value(p.file.string());
    w.key("records").value(static_cast<std::int64_t>(p.records)).key("images").value(static_cast<std::int64_t>(p.images));
    w.key("categories").value(static_cast<std::int64_t>(p.categories.size())).end_object();
  }
  w.end_array();
  w.key("unseen_categories").begin_array();
  for (const auto& c : rep.unseen_categories) w.value(c);
  w.end_array();
  w.key("errors").value(static_cast<std::int64_t>(rep.findings.size()));
  w.key("warnings").value(static_cast<std::int64_t>(rep.warnings.size()));
  w.key("findings").begin_array();
  for (const Finding& f : rep.findings) w.value(f.str());
  w.end_array();
  w.end_object();
  return w.take();
}

}  // namespace imdial::validators
