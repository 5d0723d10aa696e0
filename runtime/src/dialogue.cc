#include "imdial/runtime/dialogue.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "imdial/eval/score.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/runtime/pragmatic.h"
#include "question_strategy.h"

namespace imdial::runtime {

std::string_view to_string(Method m) {
  switch (m) {
    case Method::kSilent: return "silent";
    case Method::kLiteral: return "literal";
    case Method::kAintOnly: return "aint-only";
    case Method::kGdh: return "gdh";
    case Method::kPrograsp: return "prograsp";
    case Method::kRandomPick: return "random-pick";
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
  for (Method m : {Method::kSilent, Method::kLiteral, Method::kAintOnly, Method::kGdh, Method::kPrograsp, Method::kRandomPick})
    if (to_string(m) == text) return m;
  return make_error("unknown method '" + std::string(text) + "' (silent, literal, aint-only, gdh, prograsp, random-pick)",
                    "--method");
}

Result<Strategy> parse_strategy(std::string_view text) {
  for (Strategy s : {Strategy::kRandom, Strategy::kTop, Strategy::kInfogain})
    if (to_string(s) == text) return s;
  return make_error("unknown strategy '" + std::string(text) + "' (random, top, infogain)", "--strategy");
}

Status DialogueOptions::check() const {
  if (rounds < 1) return make_error("at least one round is needed", "--rounds");
  if (!(lambda >= 0 && lambda <= 1)) return make_error("lambda must be in [0, 1]", "--lambda");
  if (merge_iou && !(*merge_iou > 0 && *merge_iou <= 1)) return make_error("the merge IoU must be in (0, 1]", "--merge-iou");
  if (stop_at && !(*stop_at > 0 && *stop_at <= 1)) return make_error("--stop-at must be in (0, 1]", "--stop-at");
  if (label.find_first_of(" \t\n\",") != std::string::npos)
    return make_error("'" + label + "': a name without spaces, commas or quotes", "--label");
  return {};
}

std::string DialogueOptions::method_name() const {
  if (!label.empty()) return label;
  std::string name(to_string(method));
  const bool asks = method != Method::kSilent && method != Method::kGdh;
  if (asks && strategy != DialogueOptions{}.strategy) name += "-" + std::string(to_string(strategy));
  return name;
}

double DialogueOptions::effective_lambda() const {
  if (method == Method::kLiteral) return 0;
  if (method == Method::kAintOnly) return 1;
  return lambda;
}

Scene make_scene(const Record& record, const std::filesystem::path& dataset_file, const MediaRoots& roots) {
  Scene s;
  s.id = record.id;
  s.image = record.image.file.empty() ? std::string() : image_path(dataset_file, record.image.file, roots).string();
  s.size = record.image.size();
  for (const Region& r : record.regions) s.regions.push_back({r.box, r.category});
  return s;
}

namespace {

// The candidate set after a round's proposals: R grows by the proposed boxes (plain append as the
// reference; merged into a candidate they overlap with IoU >= merge_iou when that is set), each
// new one with its VG score. Returns the indices proposed this round.
std::vector<int> add_proposals(const ModuleResult& proposal, const DialogueOptions& o, std::vector<Box>& R,
                               std::vector<double>& V, std::vector<bool>& asked_before) {
  std::vector<int> proposed;
  for (std::size_t i = 0; i < proposal.boxes.size(); ++i) {
    const Box& b = proposal.boxes[i];
    int at = -1;
    if (o.merge_iou)
      for (std::size_t j = 0; j < R.size() && at < 0; ++j)
        if (iou(b, R[j]) >= *o.merge_iou) at = static_cast<int>(j);
    if (at < 0) {
      at = static_cast<int>(R.size());
      R.push_back(b);
      V.push_back(proposal.scores[i]);
      asked_before.push_back(false);
    }
    if (std::find(proposed.begin(), proposed.end(), at) == proposed.end()) proposed.push_back(at);
  }
  return proposed;
}

// SilentGrasp (VG on l) and SilentGrasp + GDH (VG on the recorded dialogue): no questions, the
// highest-VG proposal, into `trace` (which `trip` counts trips on).
// SilentGrasp and GDH: VG proposes from l (or the recorded dialogue), and the pick is the box VG
// scores highest given it. As the reference does (target=cand_bbox), several proposals are
// rescored with one score call, unless the backend declares that its propose scores are those VG
// scores already (the "propose_vg_scores" feature); a module whose propose score is one beam score
// shared by its boxes would otherwise always give the first box.
Status run_silent(const Record& record, Trace& trace, const ModuleTrip& trip, bool propose_scores_are_vg) {
  Dialogue d{record.utterance, {}};
  if (trace.options.method == Method::kGdh) {
    if (record.rounds.empty())
      return make_error("gdh feeds VG the recorded dialogue, and this record has none", "record " + record.id);
    for (const Round& r : record.rounds) d.turns.push_back({r.question, r.answer});
  }
  auto res = trip({propose_call(d)});
  if (!res) return res.error();
  trace.proposals = (*res)[0].boxes;
  trace.proposal_vg = (*res)[0].scores;
  trace.proposal_vg_from = "propose";
  if (trace.proposals.size() > 1 && !propose_scores_are_vg) {
    auto rescored = trip({score_call(d, trace.proposals)});
    if (!rescored) return rescored.error();
    trace.proposal_vg = (*rescored)[0].scores;
    trace.proposal_vg_from = "score";
  }
  if (int b = argmax(trace.proposal_vg); b >= 0) trace.box = trace.proposals[b];
  return {};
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
  const ModuleTrip trip = [&](const std::vector<ModuleCall>& calls) -> Result<std::vector<ModuleResult>> {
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
  if (o.method == Method::kSilent || o.method == Method::kGdh) {
    if (auto s = run_silent(record, trace, trip, modules.propose_scores_are_vg_scores()); !s) return s.error();
    return trace;
  }
  if (!user) return make_error("this method asks questions and needs a user", where);

  // Algorithm 1. Each round: VG's proposals join R, a strategy picks r^q and Q-gen asks, the user
  // answers, VG rescores R given the longer dialogue and A-int scores the answer for every
  // candidate, and the pragmatic posterior picks r_hat. The next round's proposals travel with
  // this round's scoring.
  const double lambda = o.effective_lambda();
  std::mt19937_64 rng(stable_hash(record.id, o.seed));
  // random-pick's draws come from a stream of their own, so its questions are prograsp's.
  std::mt19937_64 pick_rng(stable_hash(record.id + "/random-pick", o.seed));
  Dialogue d{record.utterance, {}};
  std::vector<Box> R;
  std::vector<double> V;  // log P_V(r | D_<=t-1), refreshed after every answer
  std::vector<bool> asked_before;
  auto pending = trip({propose_call(d)});
  if (!pending) return pending.error();
  ModuleResult proposal = std::move((*pending)[0]);

  for (int t = 1; t <= o.rounds; ++t) {
    RoundTrace rt;
    rt.proposed = add_proposals(proposal, o, R, V, asked_before);
    rt.candidates = R;
    if (R.empty()) {  // VG proposed nothing: there is nothing to ask about or choose
      trace.rounds.push_back(std::move(rt));
      break;
    }
    auto choice = choose_question(o, lambda, d, R, V, asked_before, rng, modules.resolves_question_refs(), trip);
    if (!choice) return choice.error();
    const int c = choice->region;
    asked_before[c] = true;
    auto answer = user->answer(record, t, R[c], choice->question);
    if (!answer) return answer.error();
    d.turns.push_back({choice->question, *answer});

    std::vector<ModuleCall> calls = {score_call(d, R), interpret_call(R, choice->question, *answer)};
    if (t < o.rounds) calls.push_back(propose_call(d));  // next round's proposals, same trip
    auto res = trip(calls);
    if (!res) return res.error();
    V = (*res)[0].scores;
    rt.vg = V;
    rt.aint = (*res)[1].scores;
    PragmaticPosterior post = pragmatic_posterior(lambda, rt.aint, rt.vg);
    rt.posterior = std::move(post.posterior);
    rt.best = post.best;
    if (o.method == Method::kRandomPick)
      rt.best = static_cast<int>(pick_rng() % R.size());  // as the random strategy draws r^q
    rt.expected_entropy = std::move(choice->expected_entropy);
    rt.asked = c;
    rt.question = std::move(choice->question);
    rt.answer = *answer;
    trace.box = R[rt.best];
    const double top = rt.posterior[rt.best];
    trace.rounds.push_back(std::move(rt));
    if (o.stop_at && top >= *o.stop_at) break;
    if (t < o.rounds) proposal = std::move((*res)[2]);
  }
  if (trace.target) {
    std::vector<std::optional<Box>> predictions;
    for (const RoundTrace& r : trace.rounds)
      if (r.best >= 0) predictions.push_back(r.candidates[r.best]);
    if (auto k = eval::ending_round(predictions, *trace.target, eval::kDefaultEfficiencyRule, o.iou))
      trace.first_hit_round = *k;
  }
  return trace;
}

namespace {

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
  for (const Box& b : v) w.value(b);
  w.end_array();
}

}  // namespace

std::string format_trace(const Trace& t, const std::vector<std::pair<std::string, std::string>>& settings_extra) {
  JsonWriter w;
  w.begin_object().key("id").value(t.id).key("method").value(t.options.method_name()).key("box");
  if (t.box) w.value(*t.box);
  else w.null();
  w.key("rounds").begin_array();
  for (const RoundTrace& r : t.rounds) {
    w.begin_object().key("box");
    if (r.best >= 0) w.value(r.candidates[r.best]);
    else w.null();
    boxes_json(w.key("candidates"), r.candidates);
    w.key("proposed").begin_array();
    for (int i : r.proposed) w.value(i);
    w.end_array();
    numbers_json(w.key("vg"), r.vg);
    numbers_json(w.key("aint"), r.aint);
    numbers_json(w.key("posterior"), r.posterior);
    if (!r.expected_entropy.empty()) numbers_json(w.key("expected_entropy"), r.expected_entropy);
    w.key("asked");
    if (r.asked >= 0) w.value(r.asked);
    else w.null();
    w.key("asked_box");
    if (r.asked >= 0) w.value(r.candidates[r.asked]);
    else w.null();
    w.key("question").value(r.question).key("answer").value(r.answer).end_object();
  }
  w.end_array();
  if (t.options.method == Method::kSilent || t.options.method == Method::kGdh) {
    boxes_json(w.key("proposals"), t.proposals);
    numbers_json(w.key("proposal_vg"), t.proposal_vg);
    w.key("proposal_vg_from").value(t.proposal_vg_from);
  }
  const DialogueOptions& o = t.options;
  w.key("settings").begin_object().key("lambda").value(o.effective_lambda()).key("rounds").value(o.rounds);
  w.key("strategy").value(to_string(o.strategy)).key("seed").value(static_cast<std::int64_t>(o.seed));
  w.key("merge_iou");
  if (o.merge_iou) w.value(*o.merge_iou);
  else w.null();
  w.key("iou").value(eval::to_string(o.iou));
  w.key("stop_at");
  if (o.stop_at) w.value(*o.stop_at);
  else w.null();
  for (const auto& [k, v] : settings_extra) w.key(k).value(v);
  w.end_object().key("target");
  if (t.target) w.value(*t.target);
  else w.null();
  w.key("first_hit_round");
  if (t.first_hit_round) w.value(*t.first_hit_round);
  else w.null();
  w.key("trips").value(static_cast<std::int64_t>(t.trips)).end_object();
  return w.take();
}

}  // namespace imdial::runtime
