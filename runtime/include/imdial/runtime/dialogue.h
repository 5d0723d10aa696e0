// Algorithm 1 of the PROGrasp paper for one dialogue, and the paper's ablations as methods.
// Definitions (runtime/README.md):
//   each round t = 1..T: VG proposes from D_<=t-1 and the boxes join the candidates R (plain
//   append, duplicates kept, as the reference; merged into an existing candidate when IoU >=
//   merge_iou only when merge_iou is set);
//   a strategy picks r^q in R (src/question_strategy.h); Q-gen asks; the user answers; D grows by
//   (q, a); the pragmatic posterior (pragmatic.h) scores every candidate with
//   s(r) = lambda * log P_A(a | r, q) + (1 - lambda) * log P_V(r | D_<=t) and r_hat = argmax s.
// Module round trips: propose+scores are batched with the previous round's scoring, so a dialogue
// makes 2T + 1 trips with random and top, and with infogain on a backend that resolves question
// refs (its questions and yes/no probes share a trip); 3T + 1 with infogain otherwise.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "imdial/eval/score.h"
#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/record.h"
#include "imdial/runtime/modules.h"
#include "imdial/runtime/users.h"

namespace imdial::runtime {

// silent: VG on l only, no questions, the highest-VG proposal (SilentGrasp);
// literal: lambda = 0 (LiteralGrasp); aint-only: lambda = 1; gdh: VG on the recorded dialogue,
// no questions, the highest-VG proposal (SilentGrasp + GDH); prograsp: Algorithm 1; random-pick:
// the paper's Random baseline (Table 3), Algorithm 1's dialogue with r_hat drawn uniformly from R
// each round (from its own seeded stream, so the questions are prograsp's).
enum class Method { kSilent, kLiteral, kAintOnly, kGdh, kPrograsp, kRandomPick };
enum class Strategy { kRandom, kTop, kInfogain };
std::string_view to_string(Method method);
std::string_view to_string(Strategy strategy);
Result<Method> parse_method(std::string_view text);
Result<Strategy> parse_strategy(std::string_view text);

struct DialogueOptions {
  Method method = Method::kPrograsp;
  int rounds = 3;             // T
  double lambda = 0.9;        // used by prograsp (literal forces 0, aint-only forces 1)
  Strategy strategy = Strategy::kRandom;
  std::uint64_t seed = 7;     // random strategy: per dialogue, from (seed, record id)
  // Unset: every proposal joins R, duplicates included (the reference's pred_bbox.extend). Set
  // (--merge-iou X): a proposal that overlaps a candidate with IoU >= X is merged into it.
  std::optional<double> merge_iou;
  // The arithmetic of every hit the runtime decides (first_hit_round, the run's and the sweep's
  // scores): the reference's float32 by default (eval/score.h); --iou double.
  eval::IouArithmetic iou = eval::kDefaultIouArithmetic;
  std::optional<double> stop_at;  // stop asking once the top posterior reaches this
  // infogain: the answers whose A-int likelihoods model the user's reply.
  std::string probe_yes = "yes";
  std::string probe_no = "no";
  // The method name the traces carry (their "method", eval's method): `--label`; empty = the
  // method's name, with "-STRATEGY" when a questioning method runs a strategy other than the
  // default (prograsp-top), so runs that differ in it can be evaluated together.
  std::string label;
  Status check() const;
  double effective_lambda() const;
  std::string method_name() const;
};

struct RoundTrace {
  std::vector<Box> candidates;      // R after this round's proposals
  std::vector<int> proposed;        // indices into candidates proposed this round (after merging)
  std::vector<double> vg;           // log P_V(r | D_<=t) per candidate
  std::vector<double> aint;         // log P_A(a_t | r, q_t) per candidate
  std::vector<double> posterior;    // softmax of the mixed score
  std::vector<double> expected_entropy;  // infogain: per candidate as r^q
  int asked = -1;                   // index of r^q_t in candidates
  std::string question, answer;
  int best = -1;                    // index of r_hat after this round
};

struct Trace {
  std::string id;
  DialogueOptions options;
  std::vector<RoundTrace> rounds;     // empty for silent and gdh
  std::vector<Box> proposals;         // silent/gdh: the VG proposals
  std::vector<double> proposal_vg;    // silent/gdh: their VG scores, the pick's argmax
  std::string proposal_vg_from;       // silent/gdh: "score" (rescored, the reference) or "propose"
  std::optional<Box> box;             // r_hat (none when VG proposed nothing)
  std::optional<Box> target;          // r*, when the record has one
  std::optional<int> first_hit_round; // first round k whose box has IoU > 0.5 with r*
  std::size_t trips = 0;              // module round trips of this dialogue
};

// The scene modules see for a record (image path resolved against the dataset file).
Scene make_scene(const Record& record, const std::filesystem::path& dataset_file, const MediaRoots& roots = {});

// Runs one dialogue. `user` may be null for silent and gdh.
Result<Trace> run_dialogue(const Record& record, const Scene& scene, ModuleBackend& modules, User* user,
                           const DialogueOptions& options);

// One trace line: a valid prediction line (eval/PREDICTIONS.md) plus the trace detail.
// `settings_extra` adds string members to "settings" (modules, user, ...).
std::string format_trace(const Trace& trace,
                         const std::vector<std::pair<std::string, std::string>>& settings_extra = {});

}  // namespace imdial::runtime
