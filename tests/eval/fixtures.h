// Small datasets and predictions made in code, each test in its own temp dir.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "imdial/eval/predictions.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/record.h"

namespace imdial::eval::testing {

// A fresh folder per test, removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("imdial_eval_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

// A record whose target is regions[0] = `target`; `others` are further candidate regions.
inline Record make_record(const std::string& id, Split split, Box target, const std::string& category = "cup",
                          std::vector<Box> others = {}) {
  Record r;
  r.id = id;
  r.split = split;
  r.image.file = "images/scene.png";
  r.image.width = 640;
  r.image.height = 480;
  r.regions.push_back({target, category, std::nullopt});
  for (const Box& b : others) r.regions.push_back({b, "other", std::nullopt});
  r.utterance = "I am thirsty";
  for (int i = 0; i < static_cast<int>(r.regions.size()); ++i) r.candidates.push_back(i);
  if (split == Split::kVal || split == Split::kTrain) {
    r.rounds.push_back(Round{0, "do you want the cup?", "yes", {0}});
  }
  r.target = 0;
  return r;
}

inline Prediction make_prediction(const std::string& id, std::optional<Box> box, const std::string& method = "m") {
  Prediction p;
  p.id = id;
  p.method = method;
  p.box = box;
  return p;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace imdial::eval::testing
