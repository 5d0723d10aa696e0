// The module process protocol (runtime/PROTOCOL.md): versioned JSON Lines over a child's
// stdin/stdout. The client side is the `process:CMD` backend; the server side serves any backend
// (imdial module-server).
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/runtime/modules.h"

namespace imdial::runtime {

inline constexpr int kProtocolVersion = 1;
inline constexpr std::string_view kProtocolName = "imdial-modules";

// Handshake features (PROTOCOL.md "Handshake"). The runtime uses a feature only with a child that
// lists it.
// An interpret call may take its question from an ask call of the same batch.
inline constexpr std::string_view kFeatureQuestionFrom = "question_from";
// The scores propose returns are per-box VG scores, the ones score gives the same boxes under the
// same dialogue. The runtime does not rely on it yet (issue 18 point 3); imdial module-check holds
// a child that lists it to it.
inline constexpr std::string_view kFeatureProposeVgScores = "propose_vg_scores";

// Starts `command` with /bin/sh -c, performs the handshake, and returns the backend. Every
// request waits at most `timeout_seconds` for its answer. A child that dies, times out or answers
// something that is not a valid response fails the request with an error naming the request id
// and the record. SIGPIPE is ignored in this process from the first call on, so that a dead child
// shows up as an error rather than killing the runtime.
Result<std::unique_ptr<ModuleBackend>> open_process_backend(const std::string& command, double timeout_seconds);

// The child's handshake answer, as read.
struct Handshake {
  std::int64_t protocol = 0;
  std::vector<std::string> modules;
  std::string score = "mean-logprob";
  std::string name;
  std::vector<std::string> features;
  bool has_feature(std::string_view feature) const;
};

// What a failed start or round trip of a process backend ran into, for callers that report on the
// module itself (imdial module-check) instead of stopping at the first error. The Error says it
// in words; this says which kind of failure it was, and where in the answer.
enum class FaultKind {
  kNone,
  kCannotStart,  // no pipes or no fork, or the shell could not run the command (status 126 or 127, no answer)
  kNotRunning,   // a request after the child ended
  kExited,       // the child exited or closed its stdout without answering
  kTimeout,      // no answer line within the timeout
  kNotJson,      // the answer line is not JSON
  kNonFinite,    // the answer holds NaN or Infinity (or a number beyond a double), which JSON cannot carry
  kWrongId,      // the answer is for another request
  kModuleError,  // the child answered {"error": ...}
  kMalformed,    // JSON of the wrong shape: a missing, unknown or mistyped key, a wrong count, a score above 0
  kHandshake,    // the handshake answer was refused: name, version, modules or score kind
  kBadCalls,     // the caller's calls were refused before sending (a question_from the child does not serve)
};
std::string_view to_string(FaultKind kind);

struct Fault {
  FaultKind kind = FaultKind::kNone;
  std::string field;  // where in the answer, when known ("results[0].scores[1]")
  // Whether the conversation can go on: false after a timeout, an exit, an answer that is not
  // JSON or is for another request (the next answer may belong to this request).
  bool in_step() const;
};

// A process backend with what the runtime does not need: the handshake as read, the fault of the
// last failed start or call, and how the child ended.
class ProcessBackend : public ModuleBackend {
 public:
  // Starts the child and performs the handshake, waiting at most `handshake_timeout_seconds` for
  // its answer (a child may load its models first). Once only.
  virtual Status start(double handshake_timeout_seconds) = 0;
  virtual const Handshake& handshake() const = 0;
  // The fault of the last failed start() or call(); kind kNone after a success.
  virtual const Fault& last_fault() const = 0;
  // After close(): how the child ended ("exited with status 0", "was stopped with SIGTERM ...").
  // `clean` is true when it exited with status 0 by itself after the shutdown request.
  struct Ending {
    bool clean = false;
    std::string description;
  };
  virtual const std::optional<Ending>& ending() const = 0;
};

// A process backend for `command` whose calls wait at most `timeout_seconds`; not started yet.
std::unique_ptr<ProcessBackend> make_process_backend(const std::string& command, double timeout_seconds);

struct ServerInfo {
  std::string name = "imdial";  // reported in the handshake
};

// Serves `backend` over the protocol until a shutdown request or the end of `in`. Bad requests get
// an error response and the server carries on; returns an error only when `out` fails.
Status serve_modules(ModuleBackend& backend, std::istream& in, std::ostream& out, const ServerInfo& info = {});

}  // namespace imdial::runtime
