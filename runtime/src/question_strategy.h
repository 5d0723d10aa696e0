// How Algorithm 1 picks the region r^q_t to ask about in round t, and its question (runtime/
// README.md, "Question strategies"). Private to runtime/src; run_dialogue calls choose_question.
//   random    uniform over R (the paper), from the dialogue's seeded generator
//   top       the highest VG score among the candidates not asked about yet
//   infogain  the candidate whose yes/no answer leaves the least expected posterior entropy
// random and top ask Q-gen for the one question (one round trip); infogain asks for a question
// per candidate and probes A-int with a yes and a no to each (one round trip when the backend
// resolves question refs, else two).
#pragma once

#include <functional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/runtime/dialogue.h"
#include "imdial/runtime/modules.h"

namespace imdial::runtime {

struct QuestionChoice {
  int region = -1;                       // index of r^q_t in R
  std::string question;                  // q_t
  std::vector<double> expected_entropy;  // infogain: per candidate as r^q
};

// One module round trip, with the runtime's checks and messages (run_dialogue's).
using ModuleTrip = std::function<Result<std::vector<ModuleResult>>(const std::vector<ModuleCall>&)>;

// R: the candidates; vg: log P_V(r | D_<=t-1) per candidate; asked_before: the candidates asked
// about in earlier rounds (top and infogain prefer the others while there are any).
Result<QuestionChoice> choose_question(const DialogueOptions& options, double lambda, const Dialogue& dialogue,
                                       const std::vector<Box>& R, const std::vector<double>& vg,
                                       const std::vector<bool>& asked_before, std::mt19937_64& rng,
                                       bool backend_resolves_refs, const ModuleTrip& trip);

// infogain's criterion for one candidate as r^q: with the prior softmax(vg), the user says yes
// with probability sum_r prior(r) * P(yes | r) (A-int's yes against no), and each answer leaves
// the pragmatic posterior of that answer; the expected entropy of that posterior.
double expected_posterior_entropy(double lambda, std::span<const double> vg, std::span<const double> prior,
                                  std::span<const double> yes, std::span<const double> no);

}  // namespace imdial::runtime
