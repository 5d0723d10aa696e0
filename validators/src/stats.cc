#include "imdial/validators/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/chart.h"
#include "imdial/formats/json.h"
#include "imdial/validators/dataset.h"
#include "imdial/validators/lexicon.h"

namespace imdial::validators {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string line_of(const std::string& label, const std::string& value) {
  std::string s = "  " + label;
  s.resize(std::max<std::size_t>(s.size() + 1, 26), ' ');
  return s + value + "\n";
}

std::string summary_text(const Summary& s) {
  if (s.n == 0) return "-";
  return "min " + num(s.min) + ", median " + num(s.median) + ", mean " + num(s.mean) + ", max " + num(s.max);
}

void write_summary(JsonWriter& w, const Summary& s) {
  w.begin_object().key("n").value(static_cast<std::int64_t>(s.n));
  w.key("min").value(s.min).key("median").value(s.median).key("mean").value(s.mean).key("max").value(s.max);
  w.end_object();
}

void write_histogram(JsonWriter& w, const IntHistogram& h) {
  w.begin_object();
  for (const auto& [k, v] : h) w.key(std::to_string(k)).value(static_cast<std::int64_t>(v));
  w.end_object();
}

// Every value from the smallest to the largest key, zeros included, as chart bars.
chart::BarChart int_bars(const IntHistogram& h, std::string title, std::string x_label) {
  chart::BarChart b;
  b.title = std::move(title);
  b.x_label = std::move(x_label);
  b.y_label = "dialogues";
  if (h.empty()) return b;
  for (int k = h.begin()->first; k <= h.rbegin()->first; ++k) {
    auto it = h.find(k);
    b.labels.push_back(std::to_string(k));
    b.values.push_back(it == h.end() ? 0.0 : static_cast<double>(it->second));
  }
  return b;
}


}  // namespace

Summary summarize(std::vector<double> v) {
  Summary s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  const std::size_t m = v.size() / 2;
  s.median = v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
  return s;
}

DatasetStats compute_stats(const std::vector<Record>& records, const std::vector<std::filesystem::path>& record_files) {
  DatasetStats st;
  st.records = records.size();
  std::set<std::string> images;
  std::map<std::string, std::set<std::string>> split_images;
  std::map<std::string, std::size_t> cats;
  std::vector<double> words, target_sides;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    const std::filesystem::path file = i < record_files.size() ? record_files[i] : std::filesystem::path();
    const std::string key = image_key(r, file);
    images.insert(key);
    const std::string split(to_string(r.split));
    st.records_per_split[split]++;
    split_images[split].insert(key);
    st.regions += r.regions.size();
    const bool target_ok = r.target >= 0 && r.target < static_cast<int>(r.regions.size());
    cats[target_ok ? category_key(r.regions[r.target].category) : std::string()]++;
    st.candidates[static_cast<int>(r.candidates.size())]++;
    st.rounds[static_cast<int>(r.rounds.size())]++;
    const std::string u = normalise_words(r.utterance);
    const int w = u.empty() ? 0 : static_cast<int>(std::count(u.begin(), u.end(), ' ') + 1);
    st.utterance_words[w]++;
    words.push_back(w);
    for (const Region& g : r.regions) st.box_sides.push_back(std::sqrt(std::max(0.0, g.box.area())));
    if (target_ok) target_sides.push_back(std::sqrt(std::max(0.0, r.regions[r.target].box.area())));
  }
  st.images = images.size();
  for (const auto& [s, v] : split_images) st.images_per_split[s] = v.size();
  st.categories.assign(cats.begin(), cats.end());
  std::stable_sort(st.categories.begin(), st.categories.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  st.utterance = summarize(words);
  st.box_side = summarize(st.box_sides);
  st.target_side = summarize(target_sides);
  return st;
}

Status StatsOptions::check() const {
  if (inputs.empty()) return make_error("no dataset file given", "DATASET");
  return {};
}

Result<StatsReport> run_stats(const StatsOptions& o) {
  if (auto s = o.check(); !s) return s.error();
  auto d = load_dataset(o.inputs, ReadOptions{});
  if (!d) return d.error();
  if (!d->read_errors.empty()) {
    Error e = d->read_errors.front();
    if (d->read_errors.size() > 1)
      e.message += " (and " + std::to_string(d->read_errors.size() - 1) + " more bad lines: imdial validate lists them)";
    return e;
  }
  std::vector<std::filesystem::path> files;
  files.reserve(d->records.size());
  for (std::size_t i = 0; i < d->records.size(); ++i) files.push_back(d->file_of(i));
  if (o.selection.active()) {
    auto kept = select_records(o.selection, d->records, o.inputs.front(), o.data_dir);
    if (!kept) return kept.error();
    if (kept->empty()) return file_error(o.inputs.front().string(), "the selection (--where / --ids) keeps none of its " +
                                                                        std::to_string(d->records.size()) + " records");
    std::vector<Record> records;
    std::vector<std::filesystem::path> kept_files;
    for (std::size_t i : *kept) {
      records.push_back(std::move(d->records[i]));
      kept_files.push_back(files[i]);
    }
    d->records = std::move(records);
    files = std::move(kept_files);
  }
  StatsReport rep;
  rep.stats = compute_stats(d->records, files);
  if (!o.plots_dir.empty()) {
    auto p = write_plots(rep.stats, o.plots_dir);
    if (!p) return p.error();
    rep.plots = std::move(*p);
  }
  return rep;
}

Result<std::vector<std::filesystem::path>> write_plots(const DatasetStats& st, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    Error e = make_error("cannot create folder: " + ec.message());
    e.file = dir.string();
    return e;
  }
  std::vector<std::pair<std::string, Result<std::string>>> charts;  // file name, PNG bytes
  {
    chart::BarChart b;
    b.title = "Dialogues per split (" + std::to_string(st.records) + " in all)";
    b.x_label = "split";
    b.y_label = "dialogues";
    for (const char* s : {"train", "val", "test-seen", "test-unseen", "test-cluttered", "unassigned"})
      if (auto it = st.records_per_split.find(s); it != st.records_per_split.end()) {
        b.labels.push_back(s);
        b.values.push_back(static_cast<double>(it->second));
      }
    charts.emplace_back("splits.png", chart::render_png(b));
  }
  {
    chart::BarChart b;
    b.horizontal = true;
    b.title = "Target categories (" + std::to_string(st.categories.size()) + ")";
    b.x_label = "dialogues";
    b.y_label = "category";
    for (const auto& [c, m] : st.categories) {
      b.labels.push_back(c.empty() ? "(none)" : c);
      b.values.push_back(static_cast<double>(m));
    }
    charts.emplace_back("categories.png", chart::render_png(b));
  }
  charts.emplace_back("candidates.png",
                      chart::render_png(int_bars(st.candidates, "Candidates per dialogue |R_0|", "candidate regions in R_0")));
  charts.emplace_back("rounds.png", chart::render_png(int_bars(st.rounds, "Question-answer rounds per dialogue", "rounds N")));
  {
    chart::Histogram h;
    h.title = "Utterance length (mean " + num(st.utterance.mean) + " words)";
    h.x_label = "words in the utterance";
    h.y_label = "dialogues";
    const int hi = st.utterance_words.empty() ? 1 : st.utterance_words.rbegin()->first + 1;
    h.origin = 0;
    h.width = 1;
    h.counts.assign(static_cast<std::size_t>(hi), 0.0);
    for (const auto& [k, v] : st.utterance_words) h.counts[static_cast<std::size_t>(k)] = static_cast<double>(v);
    charts.emplace_back("utterance_length.png", chart::render_png(h));
  }
  {
    chart::Histogram h;
    h.title = "Box size (median " + num(st.box_side.median) + " px, " + std::to_string(st.box_side.n) + " regions)";
    h.x_label = "sqrt(box area), pixels";
    h.y_label = "regions";
    const double top = std::max(1.0, st.box_side.max);
    const auto ticks = chart::nice_ticks(0, top, 25, false);
    h.width = ticks.size() > 1 ? ticks[1] - ticks[0] : 1;
    h.origin = 0;
    h.counts.assign(static_cast<std::size_t>(std::floor(top / h.width)) + 1, 0.0);
    for (double v : st.box_sides) h.counts[std::min(h.counts.size() - 1, static_cast<std::size_t>(v / h.width))] += 1;
    charts.emplace_back("box_size.png", chart::render_png(h));
  }
  std::vector<std::filesystem::path> out;
  for (auto& [name, png] : charts) {
    const auto path = dir / name;
    if (!png) {
      png.error().file = path.string();
      return png.error();
    }
    if (auto s = write_file_atomically(path, *png); !s) return s.error();
    out.push_back(path);
  }
  return out;
}

std::string format_stats_text(const DatasetStats& st) {
  std::string out;
  out += "records " + std::to_string(st.records) + ", images " + std::to_string(st.images) + ", regions " +
         std::to_string(st.regions) + ", target categories " + std::to_string(st.categories.size()) + "\n";
  out += "splits (dialogues / images):\n";
  for (const auto& [s, m] : st.records_per_split)
    out += line_of(s, std::to_string(m) + " / " + std::to_string(st.images_per_split.at(s)));
  out += "target categories (dialogues):\n";
  for (const auto& [c, m] : st.categories) out += line_of(c.empty() ? "(none)" : c, std::to_string(m));
  out += "candidates per dialogue |R_0|:\n";
  for (const auto& [k, v] : st.candidates) out += line_of(std::to_string(k), std::to_string(v));
  out += "rounds per dialogue:\n";
  for (const auto& [k, v] : st.rounds) out += line_of(std::to_string(k), std::to_string(v));
  out += "utterance length, words: " + summary_text(st.utterance) + "\n";
  out += "box size sqrt(area), px: " + summary_text(st.box_side) + "\n";
  out += "target size sqrt(area), px: " + summary_text(st.target_side) + "\n";
  return out;
}

std::string format_stats_json(const DatasetStats& st) {
  JsonWriter w;
  w.begin_object();
  w.key("records").value(static_cast<std::int64_t>(st.records));
  w.key("images").value(static_cast<std::int64_t>(st.images));
  w.key("regions").value(static_cast<std::int64_t>(st.regions));
  w.key("splits").begin_object();
  for (const auto& [s, m] : st.records_per_split)
    w.key(s).begin_object().key("records").value(static_cast<std::int64_t>(m)).key("images").value(static_cast<std::int64_t>(st.images_per_split.at(s))).end_object();
  w.end_object();
  w.key("categories").begin_array();
  for (const auto& [c, m] : st.categories)
    w.begin_object().key("category").value(c).key("dialogues").value(static_cast<std::int64_t>(m)).end_object();
  w.end_array();
  write_histogram(w.key("candidates"), st.candidates);
  write_histogram(w.key("rounds"), st.rounds);
  write_histogram(w.key("utterance_words"), st.utterance_words);
  write_summary(w.key("utterance"), st.utterance);
  write_summary(w.key("box_side"), st.box_side);
  write_summary(w.key("target_side"), st.target_side);
  w.end_object();
  return w.take();
}

}  // namespace imdial::validators
