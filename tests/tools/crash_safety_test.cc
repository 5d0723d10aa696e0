// Crash safety (docs/RELIABILITY.md): `imdial ingest`, `export` and `split` killed with SIGKILL at
// spread-out points of their run leave every output file either as it was before (an older
// complete file, or absent) or complete and new. Never part of a file. Each kill waits for the
// event it needs, an output's temporary file appearing (the command is writing), and lands a
// seeded delay after it, over [0, 1.2 x the writing time of a complete run]; the first lands at
// once, so at least one kill finds the command mid-write. A kill after the run ended checks the
// finished output, which must be the new one. No timing decides whether the test passes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fcntl.h>
#include <map>
#include <optional>
#include <random>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "imdial/formats/hash.h"
#include "support/test_support.h"

namespace imdial {
namespace {

namespace fs = std::filesystem;
using testing::slurp;
using testing::spit;

// `n` records over 16 small images (64x48, one colour each: export embeds every image, so small
// images keep the outputs to tens of MB), 4 categories.
void write_dataset(const fs::path& file, const fs::path& images, int n) {
  fs::create_directories(images);
  std::vector<std::pair<std::string, std::string>> imgs;  // name, sha256
  for (int k = 0; k < 16; ++k) {
    const std::string name = "scene" + std::to_string(k) + ".png";
    cv::Mat m(48, 64, CV_8UC3, cv::Scalar(16 * k, 255 - 16 * k, 90));
    cv::imwrite((images / name).string(), m);
    imgs.emplace_back(name, *sha256_file(images / name));
  }
  std::sort(imgs.begin(), imgs.end());
  const char* cats[] = {"mug", "bowl", "tea box", "cereal box"};
  std::string text;
  for (int i = 0; i < n; ++i) {
    const auto& [name, sha] = imgs[static_cast<std::size_t>(i) % imgs.size()];
    const int x = (i * 7) % 20, y = (i * 5) % 10;
    const char* a = cats[i % 4];
    const char* b = cats[(i + 1) % 4];
    text += R"({"imdial":1,"id":"k-)" + std::to_string(i) + R"(","split":"unassigned","image":{"file":")" +
            fs::relative(images / name, file.parent_path()).generic_string() +
            R"(","width":64,"height":48,"sha256":")" + sha + R"("},"regions":[{"box":[)" + std::to_string(x) + "," +
            std::to_string(y) + "," + std::to_string(x + 16) + "," + std::to_string(y + 20) + R"(],"category":")" + a +
            R"("},{"box":[)" + std::to_string(x + 30) + "," + std::to_string(y + 10) + "," + std::to_string(x + 44) + "," +
            std::to_string(y + 36) + R"(],"category":")" + b + R"("}],"utterance":"I would like item number )" +
            std::to_string(i) + R"(","candidates":[0,1],"rounds":[{"ask":0,"question":"Do you want the )" + a +
            R"(?","answer":"No, the other one.","candidates":[1]}],"target":1})" + "\n";
  }
  spit(file, text);
}

struct RunEnd {
  bool killed = false;        // SIGKILLed while it ran
  bool killed_writing = false;  // ... after an output's temporary file existed
  int exit_code = -1;         // when it ended by itself
  double seconds = 0;         // until it ended or was killed
};

// The command's whole run may take long on a loaded machine; beyond this something is wrong.
constexpr auto kCeiling = std::chrono::seconds(600);

// True while a command writes into `dir`: an AtomicFile temporary (".NAME.tmp.*") or export's
// staging folder (".imdial-export.*") is there.
bool has_temporary(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(".imdial-export.", 0) == 0 || (name[0] == '.' && name.find(".tmp.") != std::string::npos)) return true;
  }
  return false;
}

pid_t start(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    std::vector<char*> argv;
    std::string bin = IMDIAL_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Runs imdial with `args`. With `watch`, waits until an output's temporary file exists in that
// folder (the command is writing), then SIGKILLs it `delay` later unless it ended first; without
// it, lets it run to the end. Either wait is bounded by kCeiling, which fails the test.
RunEnd run_and_kill(const std::vector<std::string>& args, const fs::path& watch = {},
                    std::chrono::microseconds delay = std::chrono::microseconds(0)) {
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const pid_t pid = start(args);
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return {};  // and never kill(-1, ...)
  }
  RunEnd end;
  int status = 0;
  auto ended = [&] {
    if (::waitpid(pid, &status, WNOHANG) != pid) return false;
    end.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    end.seconds = since();
    return true;
  };
  auto kill_now = [&] {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    end.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    if (!end.killed) end.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);  // ended first
    end.seconds = since();
  };
  std::optional<std::chrono::steady_clock::time_point> kill_at;
  while (true) {
    if (ended()) return end;
    const auto now = std::chrono::steady_clock::now();
    if (now - t0 > kCeiling) {
      kill_now();
      ADD_FAILURE() << "imdial " << args[0] << " did not end within " << kCeiling.count() << " s";
      return end;
    }
    if (!watch.empty() && !kill_at && has_temporary(watch)) kill_at = now + delay;
    if (kill_at && now >= *kill_at) {
      // Writing until now: the kill lands mid-write unless the rename already happened.
      end.killed_writing = has_temporary(watch);
      kill_now();
      return end;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

// name -> bytes of every regular file directly in `dir`, except the temporaries of AtomicFile
// (".NAME.tmp.*"), which a killed run leaves behind and which are never read as outputs.
std::map<std::string, std::string> outputs_in(const fs::path& dir) {
  std::map<std::string, std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || (name[0] == '.' && name.find(".tmp.") != std::string::npos)) continue;
    out[name] = slurp(e.path());
  }
  return out;
}

// How long a complete run takes from its first temporary file to its end (into an empty
// `out_dir`): the window the kills are spread over. The run must succeed.
double writing_seconds(const std::vector<std::string>& args, const fs::path& out_dir) {
  fs::remove_all(out_dir);
  fs::create_directories(out_dir);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = start(args);
  EXPECT_GT(pid, 0);
  if (pid <= 0) return 0;
  std::optional<std::chrono::steady_clock::time_point> writing;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (!writing && has_temporary(out_dir)) writing = std::chrono::steady_clock::now();
    if (std::chrono::steady_clock::now() - t0 > kCeiling) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ADD_FAILURE() << "imdial " << args[0] << " did not end within " << kCeiling.count() << " s";
      return 0;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "imdial " << args[0] << " failed: the kills would test nothing";
  EXPECT_TRUE(writing.has_value()) << "no temporary output file was seen in " << out_dir;
  if (!writing) return 0;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - *writing).count();
}

// Kills `args` at `kills` points after its first temporary output file exists (the first kill at
// once, the others spread over [0, 1.2 x `window`], the writing time of a complete run); before
// each run the output folder holds `before` (older complete outputs, or nothing). After each,
// every output must equal its `before` or `after` version.
void check_kills(const std::string& what, const std::vector<std::string>& args, const fs::path& out_dir,
                 const std::map<std::string, std::string>& before, const std::map<std::string, std::string>& after,
                 double window, int kills, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  int killed = 0, killed_writing = 0, mixed = 0, renewed = 0;
  for (int k = 0; k < kills; ++k) {
    fs::remove_all(out_dir);
    fs::create_directories(out_dir);
    for (const auto& [name, bytes] : before) spit(out_dir / name, bytes);
    const double delay = k == 0 ? 0 : std::uniform_real_distribution<double>(0, 1.2 * window)(rng);
    const RunEnd end = run_and_kill(args, out_dir, std::chrono::microseconds(static_cast<long>(delay * 1e6)));
    if (!end.killed) {
      EXPECT_EQ(end.exit_code, 0) << what << ": a run that was not killed failed";
    }
    killed += end.killed;
    killed_writing += end.killed_writing;
    const auto now = outputs_in(out_dir);
    bool any_new = false, any_old = false;
    for (const auto& [name, bytes] : now) {
      auto b = before.find(name);
      auto a = after.find(name);
      const bool is_old = b != before.end() && b->second == bytes;
      const bool is_new = a != after.end() && a->second == bytes;
      EXPECT_TRUE(is_old || is_new) << what << ": " << name << " is partial or foreign after a kill " << delay
                                    << " s into writing (" << bytes.size() << " bytes; complete: "
                                    << (a == after.end() ? 0 : a->second.size()) << ")";
      any_new |= is_new && !is_old;
      any_old |= is_old && !is_new;
    }
    for (const auto& [name, bytes] : before)  // an older output is replaced, never removed
      EXPECT_TRUE(now.count(name)) << what << ": " << name << " vanished after a kill " << delay << " s into writing";
    mixed += any_new && any_old;
    renewed += any_new;
  }
  std::printf("%s: %d of %d runs killed (%d while an output was being written; writing takes %.3f s); %d left new "
              "files, %d some new and some old\n",
              what.c_str(), killed, kills, killed_writing, window, renewed, mixed);
  // The first kill comes as soon as the temporary file is seen: it finds the command writing.
  EXPECT_GE(killed_writing, 1) << what << ": no kill landed while an output was being written";
}

constexpr int kBig = 20000;  // records: each command runs for a few tenths of a second

class CrashSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    write_dataset(dir / "big.imdial.jsonl", dir / "images", kBig);
    write_dataset(dir / "small.imdial.jsonl", dir / "images", 300);
  }
  // The complete outputs of `args` (with OUT for the output folder) into `out`.
  std::map<std::string, std::string> complete(std::vector<std::string> args, const fs::path& out) {
    fs::remove_all(out);
    fs::create_directories(out);
    for (auto& a : args)
      if (a == "OUT") a = out.string();
    const RunEnd end = run_and_kill(args);
    EXPECT_EQ(end.exit_code, 0) << "imdial " << args[0] << " failed";
    return outputs_in(out);
  }
  testing::TempDir dir;
};

TEST_F(CrashSafety, ExportKilledLeavesOldOrCompleteFiles) {
  const std::string big = (dir / "big.imdial.jsonl").string(), small = (dir / "small.imdial.jsonl").string();
  const fs::path out = dir / "export";
  auto old = complete({"export", "all", small, "-o", "OUT", "--as", "ofa-tsv"}, dir / "export-old");
  auto fresh = complete({"export", "all", big, "-o", "OUT", "--as", "ofa-tsv"}, dir / "export-new");
  ASSERT_EQ(old.size(), fresh.size());
  ASSERT_GE(fresh.size(), 3u);
  const std::vector<std::string> args = {"export", "all", big, "-o", out.string(), "--as", "ofa-tsv"};
  const double d = writing_seconds(args, out);
  check_kills("export (over old files)", args, out, old, fresh, d, 8, 1);
  check_kills("export (no files yet)", args, out, {}, fresh, d, 4, 2);
}

TEST_F(CrashSafety, SplitKilledLeavesOldOrCompleteFiles) {
  const std::string big = (dir / "big.imdial.jsonl").string(), small = (dir / "small.imdial.jsonl").string();
  const fs::path out = dir / "split";
  auto old = complete({"split", small, "-o", "OUT", "--seed", "3"}, dir / "split-old");
  auto fresh = complete({"split", big, "-o", "OUT", "--seed", "3"}, dir / "split-new");
  ASSERT_TRUE(fresh.count("manifest.json")) << "split did not complete";
  const std::vector<std::string> args = {"split", big, "-o", out.string(), "--seed", "3"};
  const double d = writing_seconds(args, out);
  check_kills("split (over old files)", args, out, old, fresh, d, 8, 3);
  check_kills("split (no files yet)", args, out, {}, fresh, d, 4, 4);
}

TEST_F(CrashSafety, IngestKilledLeavesOldOrCompleteFile) {
  // A Label Studio import file of the big dataset, ingested back (dialogues as predictions).
  const fs::path tasks = dir / "tasks.json", small_tasks = dir / "small-tasks.json";
  for (const auto& [from, to] : {std::pair{dir / "big.imdial.jsonl", tasks}, std::pair{dir / "small.imdial.jsonl", small_tasks}})
    ASSERT_EQ(testing::run_imdial({"labelstudio", "tasks", from.string(), "-o", to.string(), "--image-url",
                                   "/data/local-files/?d=images/"})
                  .exit_code,
              0);
  const fs::path out = dir / "ingest";
  auto args_for = [&](const fs::path& input, const fs::path& o) {
    return std::vector<std::string>{"ingest", "labelstudio", input.string(), "--images", (dir / "images").string(),
                                    "--use-predictions", "-o", (o / "d.imdial.jsonl").string()};
  };
  fs::create_directories(dir / "ingest-old");
  fs::create_directories(dir / "ingest-new");
  ASSERT_EQ(run_and_kill(args_for(small_tasks, dir / "ingest-old")).exit_code, 0);
  ASSERT_EQ(run_and_kill(args_for(tasks, dir / "ingest-new")).exit_code, 0);
  auto old = outputs_in(dir / "ingest-old");
  auto fresh = outputs_in(dir / "ingest-new");
  ASSERT_EQ(fresh.size(), 1u) << "ingest did not complete";
  ASSERT_EQ(testing::lines_of(fresh.begin()->second).size(), static_cast<std::size_t>(kBig));
  const auto args = args_for(tasks, out);
  const double d = writing_seconds(args, out);  // creates `out`: ingest writes into an existing folder
  check_kills("ingest (over an old file)", args, out, old, fresh, d, 8, 5);
  check_kills("ingest (no file yet)", args, out, {}, fresh, d, 4, 6);
}

}  // namespace
}  // namespace imdial
