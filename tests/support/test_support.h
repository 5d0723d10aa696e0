// Helpers shared by the test suites: a temporary folder per test, running the imdial binary and
// capturing its output, reading and writing small files.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace imdial::testing {

// A fresh folder, removed when the object goes away.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("imdial-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void spit(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

// Runs the imdial binary with `args` (each quoted), stdin from /dev/null (or `stdin_file`). A
// command that does not end within the ceiling (a server started by mistake, a hang) is killed
// and fails the test loudly: exit 124 and a line on stderr.
inline constexpr int kCommandCeilingSeconds = 300;
inline RunResult run_imdial(const std::vector<std::string>& args, const std::string& stdin_file = "/dev/null") {
  TempDir tmp;
  std::string cmd = "timeout -k 10 " + std::to_string(kCommandCeilingSeconds) + " " + shell_quote(IMDIAL_BINARY);
  for (const auto& a : args) cmd += " " + shell_quote(a);
  cmd += " <" + shell_quote(stdin_file) + " >" + shell_quote((tmp / "out").string()) + " 2>" +
         shell_quote((tmp / "err").string());
  int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(tmp / "out");
  r.err = slurp(tmp / "err");
  if (r.exit_code == 124) r.err += "(the test killed the command after " + std::to_string(kCommandCeilingSeconds) + " s)\n";
  return r;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// Every path under `dir` (relative to it) with its bytes, "<dir>" for a folder: what a failed
// command must leave as it was.
inline std::vector<std::pair<std::string, std::string>> snapshot(const std::filesystem::path& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    out.emplace_back(std::filesystem::relative(e.path(), dir).string(),
                     e.is_regular_file() ? slurp(e.path()) : std::string("<dir>"));
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace imdial::testing
