// Helpers of the Label Studio tests (labelstudio_*_test.cc): the fixtures' folders, options for an
// export, and hand-written single-task exports.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "imdial/converters/labelstudio.h"
#include "support/test_support.h"

namespace imdial::converters::testing {

namespace fs = std::filesystem;
using imdial::testing::slurp;
using imdial::testing::spit;
using imdial::testing::TempDir;

inline const fs::path kSource = IMDIAL_SOURCE_DIR;
inline const fs::path kData = fs::path(IMDIAL_TEST_DATA) / "labelstudio";
inline const fs::path kImages = kSource / "data" / "examples" / "images";

inline const Record* find_record(const IngestReport& r, const std::string& id) {
  for (const Record& rec : r.dataset)
    if (rec.id == id) return &rec;
  return nullptr;
}

inline IngestOptions options_for(const fs::path& input, const fs::path& images = kImages) {
  IngestOptions o;
  o.input = input;
  o.images_dir = images;
  return o;
}

inline void expect_box(const Box& b, double x1, double y1, double x2, double y2) {
  EXPECT_NEAR(b.x1, x1, 1e-9);
  EXPECT_NEAR(b.y1, y1, 1e-9);
  EXPECT_NEAR(b.x2, x2, 1e-9);
  EXPECT_NEAR(b.y2, y2, 1e-9);
}

// A single-task export around `results` (JSON list items), image kitchen_0001.png.
inline std::string task_with(const std::string& results, const std::string& extra = "") {
  return R"([{"id": 40, "data": {"image": "kitchen_0001.png")" + extra + R"(}, "annotations": [{"id": 9, "result": [)" +
         results + "]}]}]";
}
inline std::string rect(const std::string& id, const std::string& label, const std::string& geometry,
                 const std::string& extra = R"("original_width":640,"original_height":480,"image_rotation":0)") {
  return R"({"id":")" + id + R"(","type":"rectanglelabels","from_name":"box","to_name":"scene",)" + extra +
         R"(,"value":{)" + geometry + R"(,"rotation":0,"rectanglelabels":[")" + label + R"("]}})";
}
inline const std::string kGeom = R"("x":10,"y":10,"width":20,"height":20)";
inline const std::string kUtt = R"({"id":"u","type":"textarea","from_name":"utterance","to_name":"scene","value":{"text":["hi"]}})";

}  // namespace imdial::converters::testing
