#include "imdial/runtime/users.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>

#include "imdial/formats/hash.h"

#include "imdial/eval/score.h"

namespace imdial::runtime {

// FNV's offset basis with its last decimal digit missing (14695981039346656037 written as
// 1469598103934665603). Kept: the oracle's answers and the random strategy's draws derive from it.
constexpr std::uint64_t kStableHashBasis = 1469598103934665603ULL;

std::uint64_t stable_hash(std::string_view text, std::uint64_t seed) {
  return fnv1a_64(text, kStableHashBasis ^ (seed * 0x9E3779B97F4A7C15ULL));
}

namespace {

constexpr std::array<std::string_view, 5> kAffirm = {"Yes.", "Yes, that one.", "Yes, please.", "That's right.",
                                                     "Yes, that's what I need."};
constexpr std::array<std::string_view, 4> kDeny = {"No.", "No, not that one.", "No, that's not it.", "Nope."};
constexpr std::array<std::string_view, 5> kDenyHint = {"No, I want the {category}.", "No, the {category} please.",
                                                       "No, I need the {category}.", "Not that one, the {category}.",
                                                       "No. Give me the {category}."};

class OracleUser : public User {
 public:
  explicit OracleUser(OracleOptions o) : o_(o) {}
  Result<std::string> answer(const Record& record, int round, const Box& asked, const std::string&) override {
    if (record.target < 0 || record.target >= static_cast<int>(record.regions.size()))
      return make_error("the oracle needs the target r*", "record " + record.id);
    const Region& target = record.regions[record.target];
    const std::uint64_t h = stable_hash(record.id + "#" + std::to_string(round), o_.seed);
    if (eval::is_hit(asked, target.box, o_.tau)) return std::string(kAffirm[h % kAffirm.size()]);
    if (o_.hint && !target.category.empty()) {
      std::string s(kDenyHint[h % kDenyHint.size()]);
      s.replace(s.find("{category}"), 10, target.category);
      return s;
    }
    return std::string(kDeny[h % kDeny.size()]);
  }

 private:
  OracleOptions o_;
};

class DatasetUser : public User {
 public:
  explicit DatasetUser(OracleOptions o) : o_(o), oracle_(o) {}
  Result<std::string> answer(const Record& record, int round, const Box& asked, const std::string& q) override {
    if (round >= 1 && round <= static_cast<int>(record.rounds.size())) {
      const Round& r = record.rounds[round - 1];
      if (r.ask >= 0 && r.ask < static_cast<int>(record.regions.size()) &&
          eval::is_hit(asked, record.regions[r.ask].box, o_.tau))
        return r.answer;
    }
    return oracle_.answer(record, round, asked, q);
  }

 private:
  OracleOptions o_;
  OracleUser oracle_;
};

class TerminalUser : public User {
 public:
  TerminalUser(std::istream& in, std::ostream& out) : in_(in), out_(out) {}
  Result<std::string> answer(const Record& record, int round, const Box& asked, const std::string& q) override {
    if (round == 1) out_ << "\n[" << record.id << "] you said: \"" << record.utterance << "\"\n";
    while (true) {
      // Whole pixels for a person to read (ingested boxes carry percent-conversion noise).
      const Box shown{std::round(asked.x1), std::round(asked.y1), std::round(asked.x2), std::round(asked.y2)};
      out_ << "robot (round " << round << ", region " << to_string(shown) << "): " << q << "\nyou: " << std::flush;
      std::string line;
      if (!std::getline(in_, line)) return make_error("no answer (end of input)", "record " + record.id);
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      if (!line.empty()) return line;
    }
  }

 private:
  std::istream& in_;
  std::ostream& out_;
};

}  // namespace

std::span<const std::string_view> oracle_affirmations() { return kAffirm; }
std::span<const std::string_view> oracle_denials() { return kDeny; }
std::span<const std::string_view> oracle_hinted_denials() { return kDenyHint; }

// Simulated users first: simulated_user_names() is a prefix.
constexpr std::array<std::string_view, 3> kUserNames = {"oracle", "dataset", "terminal"};
constexpr std::size_t kSimulatedUsers = 2;

std::span<const std::string_view> user_names() { return kUserNames; }
std::span<const std::string_view> simulated_user_names() { return user_names().first(kSimulatedUsers); }

namespace {
bool is_one_of(std::span<const std::string_view> names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}
std::string listed(std::span<const std::string_view> names) {
  std::string out;
  for (std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}
}  // namespace

bool is_simulated_user(std::string_view name) { return is_one_of(simulated_user_names(), name); }

Status check_user_name(std::string_view name) {
  if (is_one_of(user_names(), name)) return {};
  return make_error("unknown user '" + std::string(name) + "' (" + listed(user_names()) + ")", "--user");
}

Status check_simulated_user(std::string_view name, std::string_view who) {
  if (is_simulated_user(name)) return {};
  return make_error(std::string(who) + " needs a simulated user (" + listed(simulated_user_names()) + ")", "--user");
}

Result<std::unique_ptr<User>> make_user(const UserOptions& o) {
  if (auto s = check_user_name(o.name); !s) return s.error();
  if (o.name == "oracle") return make_oracle_user(o.oracle);
  if (o.name == "dataset") return make_dataset_user(o.oracle);
  return make_terminal_user(o.terminal_in ? *o.terminal_in : std::cin, o.terminal_out ? *o.terminal_out : std::cout);
}

std::unique_ptr<User> make_oracle_user(OracleOptions options) { return std::make_unique<OracleUser>(options); }
std::unique_ptr<User> make_dataset_user(OracleOptions options) { return std::make_unique<DatasetUser>(options); }
std::unique_ptr<User> make_terminal_user(std::istream& in, std::ostream& out) {
  return std::make_unique<TerminalUser>(in, out);
}

}  // namespace imdial::runtime
