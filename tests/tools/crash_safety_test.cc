// Crash safety (docs/RELIABILITY.md): `imdial ingest`, `export` and `split` killed with SIGKILL at
// spread-out points of their run leave every output file either as it was before (an older
// complete file, or absent) or complete and new. Never part of a file. The kill points are drawn
// from a seeded generator over [0, 1.2 x the measured duration of a complete run]. A kill after
// the run ended checks the finished output, which must be the new one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fcntl.h>
#include <map>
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
  bool killed = false;
  double seconds = 0;  // until it ended or was killed
};

// Runs imdial with `args` and SIGKILLs it after `delay` unless it ended first.
RunEnd run_and_kill(const std::vector<std::string>& args, std::chrono::microseconds delay) {
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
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
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return {};  // and never kill(-1, ...)
  }
  const auto deadline = t0 + delay;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return {false, since()};
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return {WIFSIGNALED(status), since()};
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

double seconds_of(const std::vector<std::string>& args) { return run_and_kill(args, std::chrono::seconds(600)).seconds; }

// Kills `args` at `kills` points; before each run the output folder holds `before` (older
// complete outputs, or nothing). After each, every output must equal its `before` or `after` version.
void check_kills(const std::string& what, const std::vector<std::string>& args, const fs::path& out_dir,
                 const std::map<std::string, std::string>& before, const std::map<std::string, std::string>& after,
                 double duration, int kills, std::uint64_t seed) {
  // Kill points are drawn over [0, 1.2 x the shortest complete run seen so far]: the machine's
  // load changes run times, and a run that ends before its kill point tells how long a run takes.
  std::mt19937_64 rng(seed);
  int killed = 0, mixed = 0, renewed = 0;
  for (int k = 0; k < kills; ++k) {
    fs::remove_all(out_dir);
    fs::create_directories(out_dir);
    for (const auto& [name, bytes] : before) spit(out_dir / name, bytes);
    const double delay = std::uniform_real_distribution<double>(0, 1.2 * duration)(rng);
    const RunEnd end = run_and_kill(args, std::chrono::microseconds(static_cast<long>(delay * 1e6)));
    killed += end.killed;
    if (!end.killed) duration = std::min(duration, end.seconds);
    const auto now = outputs_in(out_dir);
    bool any_new = false, any_old = false;
    for (const auto& [name, bytes] : now) {
      auto b = before.find(name);
      auto a = after.find(name);
      const bool is_old = b != before.end() && b->second == bytes;
      const bool is_new = a != after.end() && a->second == bytes;
      EXPECT_TRUE(is_old || is_new) << what << ": " << name << " is partial or foreign after a kill at " << delay
                                    << " s (" << bytes.size() << " bytes; complete: "
                                    << (a == after.end() ? 0 : a->second.size()) << ")";
      any_new |= is_new && !is_old;
      any_old |= is_old && !is_new;
    }
    for (const auto& [name, bytes] : before)  // an older output is replaced, never removed
      EXPECT_TRUE(now.count(name)) << what << ": " << name << " vanished after a kill at " << delay << " s";
    mixed += any_new && any_old;
    renewed += any_new;
  }
  std::printf("%s: %d of %d runs killed mid-way (complete run %.3f s); %d left new files, %d some new and some old\n",
              what.c_str(), killed, kills, duration, renewed, mixed);
  EXPECT_GE(killed, kills / 4) << what << ": too few kills landed before the end; the input is too small";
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
    run_and_kill(args, std::chrono::seconds(600));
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
  const double d = seconds_of(args);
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
  const double d = seconds_of(args);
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
  run_and_kill(args_for(small_tasks, dir / "ingest-old"), std::chrono::seconds(600));
  run_and_kill(args_for(tasks, dir / "ingest-new"), std::chrono::seconds(600));
  auto old = outputs_in(dir / "ingest-old");
  auto fresh = outputs_in(dir / "ingest-new");
  ASSERT_EQ(fresh.size(), 1u) << "ingest did not complete";
  ASSERT_EQ(testing::lines_of(fresh.begin()->second).size(), static_cast<std::size_t>(kBig));
  const auto args = args_for(tasks, out);
  const double d = seconds_of(args);
  check_kills("ingest (over an old file)", args, out, old, fresh, d, 8, 5);
  check_kills("ingest (no file yet)", args, out, {}, fresh, d, 4, 6);
}

}  // namespace
}  // namespace imdial
