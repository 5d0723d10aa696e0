// process:CMD: a child process speaking runtime/PROTOCOL.md over its stdin/stdout.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>
#include <algorithm>
#include <optional>

#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/runtime/protocol.h"
#include "wire.h"

namespace imdial::runtime {

std::string_view to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::kNone: return "none";
    case FaultKind::kCannotStart: return "cannot start";
    case FaultKind::kNotRunning: return "not running";
    case FaultKind::kExited: return "exited";
    case FaultKind::kTimeout: return "timeout";
    case FaultKind::kNotJson: return "not JSON";
    case FaultKind::kNonFinite: return "non-finite number";
    case FaultKind::kWrongId: return "wrong id";
    case FaultKind::kModuleError: return "module error";
    case FaultKind::kMalformed: return "malformed answer";
    case FaultKind::kHandshake: return "handshake refused";
    case FaultKind::kBadCalls: return "bad calls";
  }
  return "?";
}

bool Fault::in_step() const {
  switch (kind) {
    case FaultKind::kNone:
    case FaultKind::kNonFinite:
    case FaultKind::kModuleError:
    case FaultKind::kMalformed:
    case FaultKind::kBadCalls: return true;
    default: return false;
  }
}

bool Handshake::has_feature(std::string_view feature) const {
  return std::find(features.begin(), features.end(), feature) != features.end();
}

namespace {

using Clock = std::chrono::steady_clock;

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status));
  return "stopped";
}

std::string format_seconds(double s) {
  std::string out;
  append_json_number(out, s);
  return out;
}

std::string preview(std::string_view text) {
  std::string s(text.substr(0, 80));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  if (text.size() > 80) s += "...";
  return s;
}

class ChildProcessBackend : public ProcessBackend {
 public:
  ChildProcessBackend(std::string command, double timeout) : command_(std::move(command)), timeout_(timeout) {}
  ~ChildProcessBackend() override { (void)close(); }

  Status start(double handshake_timeout) override {
    if (started_) return fail(FaultKind::kNotRunning, "the module process was started already");
    started_ = true;
    ::signal(SIGPIPE, SIG_IGN);
    int in[2], out[2];
    if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)
      return fail(FaultKind::kCannotStart, "cannot create pipes: " + std::string(std::strerror(errno)));
    pid_ = ::fork();
    if (pid_ < 0) return fail(FaultKind::kCannotStart, "cannot fork: " + std::string(std::strerror(errno)));
    if (pid_ == 0) {
      ::dup2(in[0], 0);
      ::dup2(out[1], 1);
      ::execl("/bin/sh", "sh", "-c", command_.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    to_child_ = in[1];
    from_child_ = out[0];
    JsonWriter w;
    w.begin_object().key("hello").value(kProtocolName).key("protocol").value(kProtocolVersion).end_object();
    std::string reply;
    if (auto s = exchange(w.str(), "the handshake", handshake_timeout, reply); !s) {
      // The shell's "not found" (127) or "cannot execute" (126), before any answer.
      if (fault_.kind == FaultKind::kExited && exited_status_ && WIFEXITED(*exited_status_) &&
          (WEXITSTATUS(*exited_status_) == 126 || WEXITSTATUS(*exited_status_) == 127) && buffer_.empty())
        fault_.kind = FaultKind::kCannotStart;
      return s;
    }
    simdjson::dom::parser parser;
    simdjson::dom::element root;
    if (parser.parse(reply).get(root)) return fail(FaultKind::kNotJson, "the handshake answer is not JSON: " + preview(reply));
    FieldReader r;
    JsonObject o = r.object(root, "");
    const std::string hello = o.string("hello");
    handshake_.protocol = o.integer("protocol");
    handshake_.score = o.opt_string("score").value_or("mean-logprob");
    handshake_.modules = o.array("modules").strings();
    handshake_.name = o.opt_string("name").value_or("");
    if (o.has("features")) handshake_.features = o.array("features").strings();
    if (r.failed()) return fail(FaultKind::kHandshake, "bad handshake answer: " + r.error().str(), r.error().field);
    if (hello != kProtocolName)
      return fail(FaultKind::kHandshake, "the handshake answer is not '" + std::string(kProtocolName) + "' but '" + hello + "'", "hello");
    if (handshake_.protocol != kProtocolVersion)
      return fail(FaultKind::kHandshake, "the module speaks protocol " + std::to_string(handshake_.protocol) + ", this runtime " +
                                             std::to_string(kProtocolVersion), "protocol");
    const std::string& score = handshake_.score;
    if (score != "mean-logprob" && score != "sum-logprob")
      return fail(FaultKind::kHandshake, "unknown score kind '" + score + "' (mean-logprob, sum-logprob)", "score");
    sum_scores_ = score == "sum-logprob";
    question_refs_ = handshake_.has_feature(kFeatureQuestionFrom);
    propose_scores_ = handshake_.has_feature(kFeatureProposeVgScores);
    for (const char* need : {"vg", "qgen", "aint"})
      if (std::find(handshake_.modules.begin(), handshake_.modules.end(), need) == handshake_.modules.end())
        return fail(FaultKind::kHandshake,
                    std::string("the module process does not serve '") + need + "' (handshake modules: vg, qgen, aint)", "modules");
    fault_ = {};
    return {};
  }

  bool resolves_question_refs() const override { return question_refs_; }
  bool propose_scores_are_vg_scores() const override { return propose_scores_; }
  const Handshake& handshake() const override { return handshake_; }
  const Fault& last_fault() const override { return fault_; }
  const std::optional<Ending>& ending() const override { return ending_; }

  Result<std::vector<ModuleResult>> call(const Scene& scene, const std::vector<ModuleCall>& calls) override {
    if (pid_ <= 0) return fail(FaultKind::kNotRunning, "the module process is not running");
    if (auto s = check_calls(calls, question_refs_); !s) return fail(FaultKind::kBadCalls, s.error().str(), s.error().field);
    const std::int64_t id = ++next_id_;
    JsonWriter w;
    w.begin_object().key("id").value(id);
    wire::write_scene_members(w, scene);
    w.key("calls");
    wire::write_calls(w, calls);
    w.end_object();
    const std::string what = "request " + std::to_string(id) + " (record " + scene.id + ")";
    std::string reply;
    if (auto s = exchange(w.str(), what, timeout_, reply); !s) return s.error();
    simdjson::dom::element root;
    if (auto err = parser_.parse(reply).get(root)) {
      if (auto bad = wire::find_non_finite(reply))
        return fail(FaultKind::kNonFinite,
                    what + ": " + (bad->path.empty() ? "the answer holds " : bad->path + " is ") + bad->token +
                        ", which JSON cannot carry (a score of null means minus infinity; Python's json.dumps writes "
                        "NaN and Infinity unless allow_nan=False)",
                    bad->path);
      return fail(FaultKind::kNotJson,
                  what + ": the module process answered garbage (" + describe_json_error(err) + "): " + preview(reply));
    }
    FieldReader r;
    JsonObject o = r.object(root, "");
    const auto error = o.opt_string("error");
    const simdjson::dom::element id_value = o.required("id");
    if (!r.failed() && id_value.is_null() && error)
      return fail(FaultKind::kModuleError, what + ": the module refused the request: " + *error);
    const std::int64_t got = r.integer(id_value, "id");
    if (r.failed()) return fail(FaultKind::kMalformed, what + ": bad answer: " + r.error().str(), r.error().field);
    if (got != id) return fail(FaultKind::kWrongId, what + ": the answer is for request " + std::to_string(got), "id");
    if (error) return fail(FaultKind::kModuleError, what + ": the module failed: " + *error);
    std::vector<ModuleResult> results;
    if (auto res = o.get("results"); res && !r.failed()) results = wire::read_results(r, *res, calls, "results", sum_scores_);
    else o.required("results");
    o.no_other_keys();
    if (r.failed()) return fail(FaultKind::kMalformed, what + ": bad answer: " + r.error().str(), r.error().field);
    ++trips_;
    fault_ = {};
    return results;
  }

  Status close() override {
    if (pid_ <= 0) {
      if (to_child_ >= 0) ::close(to_child_);
      if (from_child_ >= 0) ::close(from_child_);
      to_child_ = from_child_ = -1;
      if (exited_status_ && !ending_) ending_ = Ending{false, describe_status(*exited_status_) + " before the shutdown request"};
      return {};
    }
    if (to_child_ >= 0) {
      const std::string bye = "{\"shutdown\":true}\n";
      (void)!::write(to_child_, bye.data(), bye.size());
      ::close(to_child_);
      to_child_ = -1;
    }
    // Give the child a moment to exit on its own, then ask harder.
    int status = 0;
    bool done = false;
    for (int i = 0; i < 200 && !done; ++i) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) done = true;
      else std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (done) {
      const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      ending_ = Ending{clean, describe_status(status) + " after the shutdown request"};
    }
    if (!done) {
      ::kill(pid_, SIGTERM);
      for (int i = 0; i < 100 && !done; ++i) {
        if (::waitpid(pid_, &status, WNOHANG) == pid_) done = true;
        else std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      if (done) ending_ = Ending{false, "was still running 2 s after the shutdown request; stopped with SIGTERM"};
    }
    if (!done) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      ending_ = Ending{false, "was still running 2 s after the shutdown request and 1 s after SIGTERM; killed with SIGKILL"};
    }
    if (from_child_ >= 0) ::close(from_child_);
    from_child_ = -1;
    pid_ = -1;
    return {};
  }

 private:
  Error fail(FaultKind kind, std::string message, std::string field = {}) {
    fault_ = Fault{kind, std::move(field)};
    Error e = make_error(std::move(message));
    e.file = "process:" + command_;
    return e;
  }

  // The child's exit, if it has exited (reaps it).
  std::string child_state() {
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      exited_status_ = status;
    }
    if (exited_status_) return "the module process " + describe_status(*exited_status_);
    return "the module process closed its output";
  }

  Status exchange(const std::string& request, const std::string& what, double timeout, std::string& reply) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    std::string line = request + "\n";
    std::size_t sent = 0;
    while (sent < line.size()) {
      if (auto s = wait_fd(to_child_, POLLOUT, deadline, what, timeout); !s) return s;
      ssize_t n = ::write(to_child_, line.data() + sent, line.size() - sent);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        settle();
        return fail(FaultKind::kExited, what + ": cannot send (" + child_state() + ")");
      }
      sent += static_cast<std::size_t>(n);
    }
    while (true) {
      if (auto nl = buffer_.find('\n'); nl != std::string::npos) {
        reply = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return {};
      }
      if (auto s = wait_fd(from_child_, POLLIN, deadline, what, timeout); !s) return s;
      char chunk[65536];
      ssize_t n = ::read(from_child_, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        settle();
        std::string partial = buffer_.empty() ? "" : " after a partial answer: " + preview(buffer_);
        return fail(FaultKind::kExited, what + ": " + child_state() + " without answering" + partial);
      }
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  // A child that closed its pipes is usually exiting; wait briefly so its status can be named.
  void settle() {
    for (int i = 0; i < 50 && pid_ > 0; ++i) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_status_ = status;
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  Status wait_fd(int fd, short events, Clock::time_point deadline, const std::string& what, double timeout) {
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return fail(FaultKind::kTimeout, what + ": no answer within " + format_seconds(timeout) + " s (timeout)");
      pollfd p{fd, events, 0};
      int rc = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1 << 30)));
      if (rc < 0 && errno == EINTR) continue;
      if (rc < 0) return fail(FaultKind::kExited, what + ": poll failed: " + std::strerror(errno));
      if (rc > 0) return {};
    }
  }

  std::string command_;
  double timeout_;
  bool started_ = false;
  pid_t pid_ = -1;
  int to_child_ = -1, from_child_ = -1;
  std::string buffer_;
  Handshake handshake_;
  Fault fault_;
  std::optional<Ending> ending_;
  bool sum_scores_ = false;
  bool question_refs_ = false;  // the handshake listed the feature "question_from"
  bool propose_scores_ = false; // the handshake listed the feature "propose_vg_scores"
  std::int64_t next_id_ = 0;
  std::optional<int> exited_status_;
  simdjson::dom::parser parser_;
};

}  // namespace

std::unique_ptr<ProcessBackend> make_process_backend(const std::string& command, double timeout_seconds) {
  return std::make_unique<ChildProcessBackend>(command, timeout_seconds);
}

Result<std::unique_ptr<ModuleBackend>> open_process_backend(const std::string& command, double timeout_seconds) {
  auto backend = make_process_backend(command, timeout_seconds);
  if (auto s = backend->start(timeout_seconds); !s) {
    (void)backend->close();
    return s.error();
  }
  return std::unique_ptr<ModuleBackend>(std::move(backend));
}

}  // namespace imdial::runtime
