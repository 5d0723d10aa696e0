#include "imdial/runtime/dialogue.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"

namespace imdial::runtime {

std::string_view to_string(Method m) {
  switch (m) {
    case Method::kSilent: return "silent";
    case Method::kLiteral: return "literal";
    case Method::kAintOnly: return "aint-only";
    case Method::kGdh: return "gdh";
    case Method::kPrograsp: return "prograsp";
  }
  return "?";
}

std::string_view to_string(Strategy s) {
  switch (s) {
    case Strategy::kRandom: return "random";
    case Strategy::kTop: return "top";
    case Strategy::kInfogain: return "infogain";
  }
  return "?";
}

Result<Method> parse_method(std::string_view text) {
  for (Method m : {Method::kSilent, Method::kLiteral, Method::kAintOnly, Method::kGdh, Method::kPrograsp})
    if (to_string(m) == text) return m;
  return make_error("unknown method '" + std::string(text) + "' (silent, literal, aint-only, gdh, prograsp)", "--method");
}

Result<Strategy> parse_strategy(std::string_view text) {
  for (Strategy s : {Strategy::kRandom, Strategy::kTop, Strategy::kInfogain})
    if (to_string(s) == text) return s;
  return make_error("unknown strategy '" + std::string(text) + "' (random, top, infogain)", "--strategy");
}

Status DialogueOptions::check() const {
  if (rounds < 1) return make_error("at least one round is needed", "--rounds");
  if (!(lambda >= 0 && lambda <= 1)) return make_error("lambda must be in [0, 1]", "--lambda");
  if (merge && !(merge_iou > 0 && merge_iou <= 1)) return make_error("the merge IoU must be in (0, 1]", "--merge-iou");
  if (stop_at && !(*stop_at > 0 && *stop_at <= 1)) return make_error("--stop-at must be in (0, 1]", "--stop-at");
  return {};
}

double DialogueOptions::effective_lambda() const {
  if (method == Method::kLiteral) return 0;
  if (method == Method::kAintOnly) return 1;
  return lambda;
}

Scene make_scene(const Record& record, const std::filesystem::path& dataset_file) {
  Scene s;
  s.id = record.id;
  s.image = record.image.file.empty() ? std::string() : resolve_relative(dataset_file, record.image.file).string();
  s.size = record.image.size();
  for (const Region& r : record.regions) s.regions.push_back({r.box, r.category});
  return s;
}

namespace {

// w * x, with 0 * -inf = 0: a module whose weight is zero cannot veto a candidate.
double weighted(double w, double x) { return w == 0 ? 0 : w * x; }

std::vector<double> softmax(const std::vector<double>& s) {
  std::vector<double> p(s.size(), s.empty() ? 0 : 1.0 / static_cast<double>(s.size()));
  if (s.empty()) return p;
  const double mx = *std::max_element(s.begin(), s.end());
  if (!std::isfinite(mx)) return p;
  double z = 0;
  for (std::size_t i = 0; i < s.size(); ++i) z += (p[i] = std::exp(s[i] - mx));
  for (double& x : p) x /= z;
  return p;
}

double entropy(const std::vector<double>& p) {
  double h = 0;
  for (double x : p)
    if (x > 0) h -= x * std::log(x);
  return h;
}

int argmax(const std::vector<double>& s, const std::vector<bool>* allowed = nullptr) {
  int best = -1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (allowed && !(*allowed)[i]) continue;
    if (best < 0 || s[i] > s[best]) best = static_cast<int>(i);
  }
  return best;
}

ModuleCall propose_call(const Dialogue& d) {
  ModuleCall c;
  c.kind = CallKind::kPropose;
  c.dialogue = d;
  return c;
}

}  // namespace

Result<Trace> run_dialogue(const Record& record, const Scene& scene, ModuleBackend& modules, User* user,
                           const DialogueOptions& o) {
  if (auto s = o.check(); !s) return s.error();
  Trace trace;
  trace.id = record.id;
  trace.options = o;
  if (record.target >= 0 && record.target < static_cast<int>(record.regions.size()))
    trace.target = record.regions[record.target].box;
  const std::string where = "record " + record.id;
  std::size_t trip_no = 0;
  auto trip = [&](const std::vector<ModuleCall>& calls) -> Result<std::vector<ModuleResult>> {
    auto r = modules.call(scene, calls);
    ++trip_no;
    if (!r) {
      Error e = r.error();
      if (e.message.find(record.id) == std::string::npos) e.message = where + ": " + e.message;
      return e;
    }
    for (std::size_t i = 0; i < calls.size(); ++i)
      if (auto s = check_result(calls[i], (*r)[i], where + " trip " + std::to_string(trip_no) + " call " + std::to_string(i)); !s)
        return s.error();
    ++trace.trips;
    return r;
  };
  Dialogue d{record.utterance, {}};

  if (o.method == Method::kSilent || o.method == Method::kGdh) {
    if (o.method == Method::kGdh) {
      if (record.rounds.empty()) return make_error("gdh feeds VG the recorded dialogue, and this record has none", where);
      for (const Round& r : record.rounds) d.turns.push_back({r.question, r.answer});
    }
    auto res = trip({propose_call(d)});
    if (!res) return res.error();
    trace.proposals = (*res)[0].boxes;
    trace.proposal_vg = (*res)[0].scores;
    if (int b = argmax(trace.proposal_vg); b >= 0) trace.box = trace.proposals[b];
    return trace;
  }

  if (!user) return make_error("this method asks questions and needs a user", where);
  const double lambda = o.effective_lambda();
  std::mt19937_64 rng(stable_hash(record.id, o.seed));
  std::vector<Box> R;
  std::vector<double> V;  // log P_V(r | D_<=t-1), refreshed after every answer
  std::vector<bool> asked_before;
  auto pending = trip({propose_call(d)});
  if (!pending) return pending.error();
  ModuleResult proposal = std::move((*pending)[0]);

  for (int t = 1; t <= o.rounds; ++t) {
    RoundTrace rt;
    for (std::size_t i = 0; i < proposal.boxes.size(); ++i) {
      const Box& b = proposal.boxes[i];
      int at = -1;
      if (o.merge)
        for (std::size_t j = 0; j < R.size() && at < 0; ++j)
          if (iou(b, R[j]) >= o.merge_iou) at = static_cast<int>(j);
      if (at < 0) {
        at = static_cast<int>(R.size());
        R.push_back(b);
        V.push_back(proposal.scores[i]);
        asked_before.push_back(false);
      }
      if (std::find(rt.proposed.begin(), rt.proposed.end(), at) == rt.proposed.end()) rt.proposed.push_back(at);
    }
    rt.candidates = R;
    if (R.empty()) {  // VG proposed nothing: there is nothing to ask about or choose
      trace.rounds.push_back(std::move(rt));
      break;
    }
    std::vector<bool> fresh(R.size());
    for (std::size_t i = 0; i < R.size(); ++i) fresh[i] = !asked_before[i];
    const bool any_fresh = std::find(fresh.begin(), fresh.end(), true) != fresh.end();
    const std::vector<bool>* allowed = any_fresh ? &fresh : nullptr;
    int c = -1;
    std::string question;
    switch (o.strategy) {
      case Strategy::kRandom:
        c = static_cast<int>(rng() % R.size());
        break;
      case Strategy::kTop:
        c = argmax(V, allowed);
        break;
      case Strategy::kInfogain: {
        // A question for every candidate, then A-int on a yes and a no to each. A backend that
        // resolves question refs gets both in one trip; otherwise the probes wait for the questions.
        ModuleCall ask;
        ask.kind = CallKind::kAsk;
        ask.dialogue = d;
        ask.boxes = R;
        const bool chained = modules.resolves_question_refs();
        std::vector<std::string> questions;
        if (!chained) {
          auto qs = trip({ask});
          if (!qs) return qs.error();
          questions = (*qs)[0].questions;
        }
        std::vector<ModuleCall> probes;
        if (chained) probes.push_back(ask);
        for (std::size_t k = 0; k < R.size(); ++k)
          for (const std::string* a : {&o.probe_yes, &o.probe_no}) {
            ModuleCall p;
            p.kind = CallKind::kInterpret;
            p.boxes = R;
            if (chained) p.question_from = QuestionRef{0, static_cast<int>(k)};
            else p.question = questions[k];
            p.answer = *a;
            probes.push_back(std::move(p));
          }
        auto ps = trip(probes);
        if (!ps) return ps.error();
        if (chained) {
          questions = (*ps)[0].questions;
          ps->erase(ps->begin());
        }
        const auto prior = softmax(V);
        rt.expected_entropy.assign(R.size(), 0);
        for (std::size_t k = 0; k < R.size(); ++k) {
          const auto& ay = (*ps)[2 * k].scores;
          const auto& an = (*ps)[2 * k + 1].scores;
          double p_yes = 0;
          std::vector<double> sy(R.size()), sn(R.size());
          for (std::size_t r = 0; r < R.size(); ++r) {
            const double m = std::max(ay[r], an[r]);
            const double py = std::isfinite(m) ? std::exp(ay[r] - m) / (std::exp(ay[r] - m) + std::exp(an[r] - m)) : 0.5;
            p_yes += prior[r] * py;
            sy[r] = weighted(lambda, ay[r]) + weighted(1 - lambda, V[r]);
            sn[r] = weighted(lambda, an[r]) + weighted(1 - lambda, V[r]);
          }
          rt.expected_entropy[k] = p_yes * entropy(softmax(sy)) + (1 - p_yes) * entropy(softmax(sn));
        }
        std::vector<double> neg(R.size());
        for (std::size_t k = 0; k < R.size(); ++k) neg[k] = -rt.expected_entropy[k];
        c = argmax(neg, allowed);
        question = questions[c];
        break;
      }
    }
    if (o.strategy != Strategy::kInfogain) {
      ModuleCall ask;
      ask.kind = CallKind::kAsk;
      ask.dialogue = d;
      ask.boxes = {R[c]};
      auto q = trip({ask});
      if (!q) return q.error();
      question = (*q)[0].questions[0];
    }
    asked_before[c] = true;
    auto answer = user->answer(record, t, R[c], question);
    if (!answer) return answer.error();
    d.turns.push_back({question, *answer});

    std::vector<ModuleCall> calls(2);
    calls[0].kind = CallKind::kScore;
    calls[0].dialogue = d;
    calls[0].boxes = R;
    calls[1].kind = CallKind::kInterpret;
    calls[1].boxes = R;
    calls[1].question = question;
    calls[1].answer = *answer;
    if (t < o.rounds) calls.push_back(propose_call(d));  // next round's proposals, same trip
    auto res = trip(calls);
    if (!res) return res.error();
    V = (*res)[0].scores;
    rt.vg = V;
    rt.aint = (*res)[1].scores;
    std::vector<double> s(R.size());
    for (std::size_t i = 0; i < R.size(); ++i) s[i] = weighted(lambda, rt.aint[i]) + weighted(1 - lambda, V[i]);
    rt.posterior = softmax(s);
    rt.best = argmax(s);
    rt.asked = c;
    rt.question = question;
    rt.answer = *answer;
    trace.box = R[rt.best];
    if (trace.target && !trace.first_hit_round && iou(*trace.box, *trace.target) > 0.5 &&
        is_hit(*trace.box, *trace.target, 0.5))
      trace.first_hit_round = t;
    const double top = rt.posterior[rt.best];
    trace.rounds.push_back(std::move(rt));
    if (o.stop_at && top >= *o.stop_at) break;
    if (t < o.rounds) proposal = std::move((*res)[2]);
  }
  return trace;
}

namespace {

void box_json(JsonWriter& w, const Box& b) { w.begin_array().value(b.x1).value(b.y1).value(b.x2).value(b.y2).end_array(); }

void numbers_json(JsonWriter& w, const std::vector<double>& v) {
  w.begin_array();
  for (double x : v) {
    if (std::isfinite(x)) w.value(x);
    else w.null();
  }
  w.end_array();
}

void boxes_json(JsonWriter& w, const std::vector<Box>& v) {
  w.begin_array();
  for (const Box& b : v) box_json(w, b);
  w.end_array();
}

}  // namespace

std::string format_trace(const Trace& t, const std::vector<std::pair<std::string, std::string>>& settings_extra) {
  JsonWriter w;
  w.begin_object().key("id").value(t.id).key("method").value(to_string(t.options.method)).key("box");
  if (t.box) box_json(w, *t.box);
  else w.null();
  w.key("rounds").begin_array();
  for (const RoundTrace& r : t.rounds) {
    w.begin_object().key("box");
    if (r.best >= 0) box_json(w, r.candidates[r.best]);
    else w.null();
    w.key("candidates");
    boxes_json(w, r.candidates);
    w.key("proposed").begin_array();
    for (int i : r.proposed) w.value(i);
    w.end_array();
    w.key("vg");
    numbers_json(w, r.vg);
    w.key("aint");
    numbers_json(w, r.aint);
    w.key("posterior");
    numbers_json(w, r.posterior);
    if (!r.expected_entropy.empty()) {
      w.key("expected_entropy");
      numbers_json(w, r.expected_entropy);
    }
    w.key("asked");
    if (r.asked >= 0) w.value(r.asked);
    else w.null();
    w.key("asked_box");
    if (r.asked >= 0) box_json(w, r.candidates[r.asked]);
    else w.null();
    w.key("question").value(r.question).key("answer").value(r.answer).end_object();
  }
  w.end_array();
  if (t.options.method == Method::kSilent || t.options.method == Method::kGdh) {
    w.key("proposals");
    boxes_json(w, t.proposals);
    w.key("proposal_vg");
    numbers_json(w, t.proposal_vg);
  }
  const DialogueOptions& o = t.options;
  w.key("settings").begin_object().key("lambda").value(o.effective_lambda()).key("rounds").value(o.rounds);
  w.key("strategy").value(to_string(o.strategy)).key("seed").value(static_cast<std::int64_t>(o.seed));
  w.key("merge_iou");
  if (o.merge) w.value(o.merge_iou);
  else w.null();
  w.key("stop_at");
  if (o.stop_at) w.value(*o.stop_at);
  else w.null();
  for (const auto& [k, v] : settings_extra) w.key(k).value(v);
  w.end_object().key("target");
  if (t.target) box_json(w, *t.target);
  else w.null();
  w.key("first_hit_round");
  if (t.first_hit_round) w.value(*t.first_hit_round);
  else w.null();
  w.key("trips").value(static_cast<std::int64_t>(t.trips)).end_object();
  return w.take();
}

}  // namespace imdial::runtime
