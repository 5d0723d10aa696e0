#include "imdial/runtime/baseline.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "imdial/eval/score.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"

namespace imdial::runtime {

std::vector<std::string> tokenize(std::string_view text) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c)) {
      cur += static_cast<char>(std::tolower(c));
    } else if (!cur.empty()) {
      out.push_back(std::move(cur));
      cur.clear();
    }
  }
  if (!cur.empty()) out.push_back(std::move(cur));
  return out;
}

namespace {

constexpr double kFloor = 1e-4;  // smallest probability a baseline module gives

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// The longest category named in `text` as whole words.
std::string mentioned_category(std::string_view text, const std::vector<std::string>& categories) {
  const auto words = tokenize(text);
  std::string joined = " ";
  for (const auto& w : words) joined += w + " ";
  std::string best;
  for (const auto& c : categories) {
    const auto cw = tokenize(c);
    if (cw.empty()) continue;
    std::string needle = " ";
    for (const auto& w : cw) needle += w + " ";
    if (joined.find(needle) != std::string::npos && needle.size() > best.size() + 2) best = c;
  }
  return best;
}

double polarity_yes(const BaselineModel& m, std::string_view answer) {
  const double v = static_cast<double>(m.vocabulary);
  double logit = std::log((m.yes_docs + 1) / (m.no_docs + 1));
  for (const auto& w : tokenize(answer)) {
    auto get = [&](const std::map<std::string, double>& counts) {
      auto it = counts.find(w);
      return it == counts.end() ? 0.0 : it->second;
    };
    logit += std::log((get(m.yes_counts) + m.alpha) / (m.yes_total + m.alpha * v)) -
             std::log((get(m.no_counts) + m.alpha) / (m.no_total + m.alpha * v));
  }
  return 1 / (1 + std::exp(-logit));
}

// The words VG conditions on: l, every answer, and the questions whose answer reads as "yes".
std::vector<std::string> vg_words(const BaselineModel& m, const Dialogue& d) {
  auto words = tokenize(d.utterance);
  for (const Turn& t : d.turns) {
    for (auto& w : tokenize(t.answer)) words.push_back(std::move(w));
    if (polarity_yes(m, t.answer) >= 0.5)
      for (auto& w : tokenize(t.question)) words.push_back(std::move(w));
  }
  return words;
}

double category_score(const BaselineModel& m, const std::string& category, const std::vector<std::string>& words) {
  const double v = static_cast<double>(m.vocabulary);
  auto it = m.vg_counts.find(category);
  auto tot = m.vg_totals.find(category);
  const double total = tot == m.vg_totals.end() ? 0 : tot->second;
  double s = 0;
  for (const auto& w : words) {
    double n = 0;
    if (it != m.vg_counts.end()) {
      auto wi = it->second.find(w);
      if (wi != it->second.end()) n = wi->second;
    }
    s += std::log((n + m.alpha) / (total + m.alpha * v));
  }
  return s;
}

// log-softmax over the scene's regions of the category scores.
std::vector<double> region_log_posterior(const BaselineModel& m, const Scene& scene, const Dialogue& d) {
  const auto words = vg_words(m, d);
  std::vector<double> s;
  for (const auto& r : scene.regions) s.push_back(category_score(m, r.category, words));
  if (s.empty()) return s;
  const double mx = *std::max_element(s.begin(), s.end());
  double z = 0;
  for (double x : s) z += std::exp(x - mx);
  for (double& x : s) x = x - mx - std::log(z);
  return s;
}

// The scene region a box is (max IoU >= 0.5), or -1.
int match_region(const Scene& scene, const Box& box) {
  int best = -1;
  double best_iou = 0.5;
  for (std::size_t i = 0; i < scene.regions.size(); ++i) {
    const double v = iou(box, scene.regions[i].box);
    if (v >= best_iou) {
      best_iou = v;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::vector<std::string> scene_categories(const BaselineModel& m, const Scene& scene) {
  std::vector<std::string> cats = m.categories;
  for (const auto& r : scene.regions)
    if (!r.category.empty() && std::find(cats.begin(), cats.end(), r.category) == cats.end()) cats.push_back(r.category);
  return cats;
}

class BaselineBackend : public ModuleBackend {
 public:
  explicit BaselineBackend(BaselineModel m) : m_(std::move(m)) {}

  bool resolves_question_refs() const override { return true; }
  // propose scores each box by region_log_posterior, exactly what score returns for it.
  bool propose_scores_are_vg_scores() const override { return true; }

  Result<std::vector<ModuleResult>> call(const Scene& scene, const std::vector<ModuleCall>& calls) override {
    if (auto s = check_calls(calls); !s) return s.error();
    std::vector<ModuleResult> out;
    for (std::size_t call_no = 0; call_no < calls.size(); ++call_no) {
      const ModuleCall& c = calls[call_no];
      ModuleResult r;
      switch (c.kind) {
        case CallKind::kPropose: {
          const auto lp = region_log_posterior(m_, scene, c.dialogue);
          std::vector<int> order(lp.size());
          for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
          std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return lp[a] > lp[b]; });
          const std::size_t k = static_cast<std::size_t>(c.dialogue.turns.empty() ? m_.propose_initial : m_.propose_after);
          for (std::size_t i = 0; i < std::min(k, order.size()); ++i) {
            r.boxes.push_back(scene.regions[order[i]].box);
            r.scores.push_back(lp[order[i]]);
          }
          break;
        }
        case CallKind::kScore: {
          const auto lp = region_log_posterior(m_, scene, c.dialogue);
          for (const Box& b : c.boxes) {
            const int i = match_region(scene, b);
            r.scores.push_back(i < 0 ? std::log(kFloor) : lp[i]);
          }
          break;
        }
        case CallKind::kAsk: {
          const std::string tmpl = m_.templates.empty() ? "Do you need the {category}?" : m_.templates.front().first;
          for (const Box& b : c.boxes) {
            const int i = match_region(scene, b);
            std::string cat = i < 0 || scene.regions[i].category.empty() ? "object" : scene.regions[i].category;
            std::string q = tmpl;
            if (auto pos = q.find("{category}"); pos != std::string::npos) q.replace(pos, 10, cat);
            r.questions.push_back(std::move(q));
          }
          break;
        }
        case CallKind::kInterpret: {
          const auto cats = scene_categories(m_, scene);
          const std::string asked = mentioned_category(question_of(calls, call_no, out), cats);
          std::string named = mentioned_category(c.answer, cats);
          if (named == asked) named.clear();
          const double yes = polarity_yes(m_, c.answer);
          const double rho = m_.mention_reliability;
          for (const Box& b : c.boxes) {
            const int i = match_region(scene, b);
            const std::string cat = i < 0 ? std::string() : scene.regions[i].category;
            double p = asked.empty() ? 0.5 : (!cat.empty() && cat == asked ? yes : 1 - yes);
            if (!named.empty()) p = cat == named ? std::max(p, rho) : p * (1 - rho);
            r.scores.push_back(std::log(std::clamp(p, kFloor, 1.0)));
          }
          break;
        }
      }
      out.push_back(std::move(r));
    }
    ++trips_;
    return out;
  }

 private:
  BaselineModel m_;
};

void add_words(std::map<std::string, double>& counts, double& total, const std::vector<std::string>& words,
               std::set<std::string>& vocab) {
  for (const auto& w : words) {
    counts[w] += 1;
    total += 1;
    vocab.insert(w);
  }
}

std::string category_of(const Record& r, int index) {
  return index >= 0 && index < static_cast<int>(r.regions.size()) ? r.regions[index].category : std::string();
}

bool round_affirmed(const Record& rec, const Round& round) {
  return eval::is_hit(rec.regions[round.ask].box, rec.regions[rec.target].box, 0.5);
}

void recount_totals(BaselineModel& m) {
  m.vg_totals.clear();
  for (const auto& [c, words] : m.vg_counts) {
    double t = 0;
    for (const auto& [w, n] : words) t += n;
    m.vg_totals[c] = t;
  }
  m.yes_total = m.no_total = 0;
  for (const auto& [w, n] : m.yes_counts) m.yes_total += n;
  for (const auto& [w, n] : m.no_counts) m.no_total += n;
}

}  // namespace

Result<BaselineModel> train_baseline(const std::vector<Record>& train, TrainReport* report) {
  BaselineModel m;
  std::set<std::string> vocab, cats;
  std::map<std::string, int> templates;
  double r0 = 0, rn = 0, n0 = 0, nn = 0, mentions = 0, mention_hits = 0;
  TrainReport rep;
  for (const Record& rec : train) {
    const std::string target = category_of(rec, rec.target);
    if (target.empty()) continue;
    ++rep.records;
    for (const auto& reg : rec.regions)
      if (!reg.category.empty()) cats.insert(reg.category);
    const auto utter = tokenize(rec.utterance);
    std::set<std::string> r0cats;
    for (int i : rec.candidates)
      if (!category_of(rec, i).empty()) r0cats.insert(category_of(rec, i));
    if (r0cats.empty()) r0cats.insert(target);
    for (const auto& c : r0cats) add_words(m.vg_counts[c], m.vg_totals[c], utter, vocab);
    r0 += static_cast<double>(rec.candidates.size());
    n0 += 1;
    for (const Round& round : rec.rounds) {
      ++rep.rounds;
      const bool yes = round_affirmed(rec, round);
      const auto answer = tokenize(round.answer);
      std::set<std::string> rcats;
      for (int i : round.candidates)
        if (!category_of(rec, i).empty()) rcats.insert(category_of(rec, i));
      if (rcats.empty()) rcats.insert(target);
      for (const auto& c : rcats) {
        add_words(m.vg_counts[c], m.vg_totals[c], answer, vocab);
        if (yes) add_words(m.vg_counts[c], m.vg_totals[c], tokenize(round.question), vocab);
      }
      rn += static_cast<double>(round.candidates.size());
      nn += 1;
      add_words(yes ? m.yes_counts : m.no_counts, yes ? m.yes_total : m.no_total, answer, vocab);
      (yes ? m.yes_docs : m.no_docs) += 1;
      const std::string asked = category_of(rec, round.ask);
      if (!asked.empty()) {
        const std::string q = lower(round.question);
        if (auto pos = q.find(lower(asked)); pos != std::string::npos) {
          std::string t = round.question;
          t.replace(pos, asked.size(), "{category}");
          templates[t] += 1;
        }
      }
    }
  }
  if (rep.records == 0) return make_error("no train record has a target with a category; the baseline learns from categories");
  m.categories.assign(cats.begin(), cats.end());
  // Mention reliability: denials that name a category other than the asked one.
  for (const Record& rec : train) {
    if (category_of(rec, rec.target).empty()) continue;
    for (const Round& round : rec.rounds) {
      const std::string named = mentioned_category(round.answer, m.categories);
      if (named.empty() || named == category_of(rec, round.ask)) continue;
      mentions += 1;
      if (named == category_of(rec, rec.target)) mention_hits += 1;
    }
  }
  m.mention_reliability = (mention_hits + 1) / (mentions + 2);
  m.vocabulary = std::max<std::size_t>(vocab.size(), 1);
  auto clamp_k = [](double mean) { return std::clamp(static_cast<int>(std::lround(mean)), 1, 5); };
  m.propose_initial = n0 > 0 ? clamp_k(r0 / n0) : 3;
  m.propose_after = nn > 0 ? clamp_k(rn / nn) : 1;
  for (const auto& [t, n] : templates) m.templates.emplace_back(t, n);
  std::stable_sort(m.templates.begin(), m.templates.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  rep.templates = m.templates.size();
  rep.categories = m.categories.size();
  if (report) *report = rep;
  return m;
}

std::string format_baseline_model(const BaselineModel& m) {
  JsonWriter w;
  auto counts = [&](const std::map<std::string, double>& c) {
    w.begin_object();
    for (const auto& [k, v] : c) w.key(k).value(v);
    w.end_object();
  };
  w.begin_object().key("imdial_baseline").value(m.version).key("alpha").value(m.alpha);
  w.key("vocabulary").value(static_cast<std::int64_t>(m.vocabulary));
  w.key("propose_initial").value(m.propose_initial).key("propose_after").value(m.propose_after);
  w.key("mention_reliability").value(m.mention_reliability);
  w.key("categories").begin_array();
  for (const auto& c : m.categories) w.value(c);
  w.end_array().key("templates").begin_array();
  for (const auto& [t, n] : m.templates) w.begin_object().key("template").value(t).key("count").value(n).end_object();
  w.end_array().key("polarity").begin_object().key("yes_docs").value(m.yes_docs).key("no_docs").value(m.no_docs).key("yes");
  counts(m.yes_counts);
  w.key("no");
  counts(m.no_counts);
  w.end_object().key("vg").begin_object();
  for (const auto& [c, words] : m.vg_counts) {
    w.key(c);
    counts(words);
  }
  w.end_object().end_object();
  return w.take() + "\n";
}

namespace {

void read_baseline_model(FieldReader& r, JsonObject& o, BaselineModel& m) {
  m.version = static_cast<int>(o.integer("imdial_baseline"));
  if (!r.failed() && m.version != 1) r.fail("imdial_baseline", "unsupported model version " + std::to_string(m.version));
  m.alpha = o.number("alpha");
  m.vocabulary = static_cast<std::size_t>(std::max<std::int64_t>(o.integer("vocabulary"), 1));
  m.propose_initial = static_cast<int>(o.integer("propose_initial"));
  m.propose_after = static_cast<int>(o.integer("propose_after"));
  m.mention_reliability = o.number("mention_reliability");
  m.categories = o.array("categories").strings();
  auto read_counts = [&](JsonObject obj, std::map<std::string, double>& out) {
    if (!obj.valid()) return;
    for (auto [k, v] : obj.raw()) out[std::string(k)] = r.number(v, join_path(obj.path(), k));
  };
  o.array("templates").for_each_object([&](JsonObject& t) {
    std::string text = t.string("template");
    int n = static_cast<int>(t.integer("count"));
    t.no_other_keys();
    m.templates.emplace_back(std::move(text), n);
  });
  JsonObject pol = o.object("polarity");
  m.yes_docs = pol.number("yes_docs");
  m.no_docs = pol.number("no_docs");
  read_counts(pol.object("yes"), m.yes_counts);
  read_counts(pol.object("no"), m.no_counts);
  pol.no_other_keys();
  JsonObject vg = o.object("vg");
  if (vg.valid())
    for (auto [c, v] : vg.raw()) read_counts(r.object(v, join_path("vg", c)), m.vg_counts[std::string(c)]);
  o.no_other_keys();
}

}  // namespace

Result<BaselineModel> parse_baseline_model(std::string_view json, std::string_view file_name) {
  auto m = read_json_document<BaselineModel>(json, file_name, read_baseline_model);
  if (m) recount_totals(*m);
  return m;
}

Result<BaselineModel> load_baseline_model(const std::filesystem::path& file) {
  auto text = read_input(file, "a baseline model (JSON)", false);
  if (!text) return text.error();
  return parse_baseline_model(*text, file.string());
}

std::unique_ptr<ModuleBackend> make_baseline_backend(BaselineModel model) {
  return std::make_unique<BaselineBackend>(std::move(model));
}

BaselineAccuracy evaluate_baseline(const BaselineModel& m, const std::vector<Record>& records) {
  BaselineAccuracy a;
  BaselineBackend backend(m);
  double top1 = 0, recall = 0, gdh = 0, qexact = 0, pol = 0, atop = 0;
  for (const Record& rec : records) {
    if (rec.target < 0 || rec.target >= static_cast<int>(rec.regions.size())) continue;
    ++a.records;
    Scene scene;
    scene.id = rec.id;
    scene.size = rec.image.size();
    for (const auto& reg : rec.regions) scene.regions.push_back({reg.box, reg.category});
    const Box target = rec.regions[rec.target].box;
    Dialogue d{rec.utterance, {}};
    std::vector<ModuleCall> calls(1);
    calls[0].dialogue = d;
    auto res = backend.call(scene, calls);
    const auto& boxes = (*res)[0].boxes;
    if (!boxes.empty() && eval::is_hit(boxes[0], target, 0.5)) top1 += 1;
    if (eval::upper_bound_hit(boxes, target, 0.5)) recall += 1;
    for (const Round& round : rec.rounds) d.turns.push_back({round.question, round.answer});
    calls[0].dialogue = d;
    res = backend.call(scene, calls);
    if (!(*res)[0].boxes.empty() && eval::is_hit((*res)[0].boxes[0], target, 0.5)) gdh += 1;
    for (const Round& round : rec.rounds) {
      ++a.rounds;
      auto q = backend.call(scene, {ask_call({rec.utterance, {}}, {rec.regions[round.ask].box})});
      if (lower((*q)[0].questions[0]) == lower(round.question)) qexact += 1;
      const bool yes = round_affirmed(rec, round);
      if ((polarity_yes(m, round.answer) >= 0.5) == yes) pol += 1;
      ModuleCall in = interpret_call({}, round.question, round.answer);
      for (int i : rec.candidates) in.boxes.push_back(rec.regions[i].box);
      auto s = backend.call(scene, {in});
      const auto& sc = (*s)[0].scores;
      if (!sc.empty()) {
        const auto best = std::max_element(sc.begin(), sc.end()) - sc.begin();
        if (rec.candidates[best] == rec.target) atop += 1;
      }
    }
  }
  const double n = std::max<double>(a.records, 1), nr = std::max<double>(a.rounds, 1);
  a.vg_top1 = top1 / n;
  a.vg_recall = recall / n;
  a.vg_top1_gdh = gdh / n;
  a.qgen_exact = qexact / nr;
  a.aint_polarity = pol / nr;
  a.aint_top1 = atop / nr;
  return a;
}

Status TrainBaselineOptions::check() const {
  if (train.empty()) return make_error("a train file is needed", "TRAIN");
  if (output.empty()) return make_error("an output model file is needed", "-o");
  return {};
}

Result<TrainBaselineResult> train_baseline_file(const TrainBaselineOptions& o) {
  if (auto s = o.check(); !s) return s.error();
  auto train = read_imdial_file(o.train);
  if (!train.ok()) return train.errors.front();
  TrainBaselineResult result;
  auto model = train_baseline(train.records, &result.report);
  if (!model) {
    Error e = model.error();
    e.file = o.train.string();
    return e;
  }
  result.train_accuracy = evaluate_baseline(*model, train.records);
  if (!o.val.empty()) {
    auto val = read_imdial_file(o.val);
    if (!val.ok()) return val.errors.front();
    result.val_accuracy = evaluate_baseline(*model, val.records);
  }
  if (auto s = write_file_atomically(o.output, format_baseline_model(*model)); !s) return s.error();
  return result;
}

}  // namespace imdial::runtime
