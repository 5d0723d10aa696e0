// Who answers the robot's questions: a person at a terminal, an oracle simulated from the ground
// truth, or the dataset's recorded human answers (falling back to the oracle).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/formats/record.h"

namespace imdial::runtime {

class User {
 public:
  virtual ~User() = default;
  // The answer to question `question` about box `asked` in round `round` (1-based) of `record`.
  virtual Result<std::string> answer(const Record& record, int round, const Box& asked, const std::string& question) = 0;
};

struct OracleOptions {
  bool hint = false;      // a denial names the target's category ("No, I want the mug.")
  std::uint64_t seed = 7;  // picks the template, per (seed, record id, round)
  double tau = 0.5;        // affirm iff IoU(asked, r*) >= tau (reference hit test)
};

// Templates, documented in runtime/README.md.
std::span<const std::string_view> oracle_affirmations();
std::span<const std::string_view> oracle_denials();
std::span<const std::string_view> oracle_hinted_denials();  // with "{category}"

std::unique_ptr<User> make_oracle_user(OracleOptions options);
// The recorded answer a_n when `asked` hits the recorded r^q_n (IoU >= options.tau) in round n;
// otherwise the oracle's.
std::unique_ptr<User> make_dataset_user(OracleOptions options);
// Prints the question on `out`, reads one line from `in`; an empty line repeats the prompt, the
// end of input is an error.
std::unique_ptr<User> make_terminal_user(std::istream& in, std::ostream& out);

// The users by name (--user): "oracle" and "dataset" are simulated from the record, "terminal"
// is a person.
std::span<const std::string_view> user_names();            // oracle, dataset, terminal
std::span<const std::string_view> simulated_user_names();  // oracle, dataset
bool is_simulated_user(std::string_view name);
// An error on --user unless `name` is one of user_names(): "unknown user 'x' (oracle, ...)".
Status check_user_name(std::string_view name);
// An error on --user unless `name` is a simulated user: "<who> needs a simulated user (oracle, dataset)".
Status check_simulated_user(std::string_view name, std::string_view who);

struct UserOptions {
  std::string name = "oracle";          // one of user_names()
  OracleOptions oracle;                 // oracle and dataset (the dataset user's fallback)
  std::istream* terminal_in = nullptr;  // terminal: where answers are read (default std::cin)
  std::ostream* terminal_out = nullptr; // terminal: where questions go (default std::cout)
};
// The user `options.name` names; check_user_name's error for any other name.
Result<std::unique_ptr<User>> make_user(const UserOptions& options);

// The stable 64-bit hash that per-dialogue seeds derive from: FNV-1a (formats/hash.h) from a
// basis that mixes in `seed`.
std::uint64_t stable_hash(std::string_view text, std::uint64_t seed = 0);

}  // namespace imdial::runtime
