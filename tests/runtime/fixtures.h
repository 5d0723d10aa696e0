// Shared fixtures of the runtime tests: a temp dir per test, a scripted backend, a trained model.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/runtime/baseline.h"
#include "imdial/runtime/modules.h"

namespace imdial::runtime::testing {

inline std::filesystem::path make_temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("imdial_rt_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A backend that answers each call with a function, counting trips and remembering calls.
class ScriptedBackend : public ModuleBackend {
 public:
  std::function<ModuleResult(const ModuleCall&)> answer;
  std::vector<std::vector<ModuleCall>> seen;
  bool question_refs = false;  // what resolves_question_refs() says
  bool propose_scores = false;  // what propose_scores_are_vg_scores() says
  bool resolves_question_refs() const override { return question_refs; }
  bool propose_scores_are_vg_scores() const override { return propose_scores; }
  Result<std::vector<ModuleResult>> call(const Scene&, const std::vector<ModuleCall>& calls) override {
    if (auto s = check_calls(calls); !s) return s.error();
    seen.push_back(calls);
    std::vector<ModuleResult> out;
    for (std::size_t i = 0; i < calls.size(); ++i) {
      ModuleCall c = calls[i];
      c.question = question_of(calls, i, out);
      out.push_back(answer(c));
    }
    ++trips_;
    return out;
  }
};

inline std::string run_binary(const std::string& args, int* rc, const std::string& stdin_text = {}) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto out = dir / ("imdial_rt_out_" + std::to_string(::getpid()));
  const auto in = dir / ("imdial_rt_in_" + std::to_string(::getpid()));
  { std::ofstream(in) << stdin_text; }
  const std::string cmd = std::string(IMDIAL_BINARY) + " " + args + " <" + in.string() + " >" + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  *rc = WEXITSTATUS(status);
  std::ifstream f(out);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A synthetic train/val pair and a model trained on the train part, in `dir`.
struct TrainedBaseline {
  std::filesystem::path train, val, model;
};
inline TrainedBaseline train_synthetic(const std::filesystem::path& dir, std::size_t n_train = 200, std::size_t n_val = 40,
                                       bool images = false) {
  EXPECT_TRUE(write_synthetic_splits(dir, 3, n_train, n_val, images).ok());
  TrainedBaseline t{dir / "train.imdial.jsonl", dir / "val.imdial.jsonl", dir / "model.json"};
  TrainBaselineOptions o;
  o.train = t.train;
  o.output = t.model;
  auto r = train_baseline_file(o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().str());
  return t;
}

}  // namespace imdial::runtime::testing
