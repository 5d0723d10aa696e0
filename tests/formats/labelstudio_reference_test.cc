// formats/labelstudio_reference.h: where a Label Studio reference points under a folder.
#include "imdial/formats/labelstudio_reference.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace imdial {
namespace {

namespace fs = std::filesystem;

TEST(LabelStudioReference, CandidatesInTheOrderTried) {
  EXPECT_TRUE(is_labelstudio_reference("/data/upload/3/1f2e3d4c-kitchen.png"));
  EXPECT_TRUE(is_labelstudio_reference("/data/local-files/?d=imdial/a%20b.png"));
  EXPECT_TRUE(is_labelstudio_reference("s3://bucket/scenes/a.png"));
  EXPECT_FALSE(is_labelstudio_reference("images/a.png"));
  EXPECT_EQ(labelstudio_image_candidates("/data/upload/3/1f2e3d4c-kitchen.png", "root"),
            (std::vector<fs::path>{"root/3/1f2e3d4c-kitchen.png", "root/1f2e3d4c-kitchen.png", "root/kitchen.png"}));
  EXPECT_EQ(labelstudio_image_candidates("/data/local-files/?d=imdial/a%20b.png", "root"),
            (std::vector<fs::path>{"root/imdial/a b.png", "root/a b.png"}));
  EXPECT_EQ(labelstudio_local_name("/data/upload/3/1f2e3d4c-kitchen.png"), "kitchen.png");
}

// A reference never leads out of the folder: no "..", and no root ("%2F" decodes to "/").
TEST(LabelStudioReference, NeverLeavesTheFolder) {
  for (const char* ref : {"/data/upload/3/%2Fetc%2Fpasswd", "/data/upload/3/..%2F..%2Fetc%2Fpasswd",
                          "/data/local-files/?d=..%2F..%2Fetc%2Fpasswd", "s3://bucket/%2Fetc/passwd",
                          "s3://bucket/../../etc/passwd", "https://host/%2E%2E/%2E%2E/etc/passwd"}) {
    const auto candidates = labelstudio_image_candidates(ref, "root");
    for (const fs::path& c : candidates) {
      const fs::path n = c.lexically_normal();
      EXPECT_EQ(n.begin()->string(), "root") << ref << " -> " << c;
      EXPECT_EQ(n.lexically_relative("root").begin()->string() == "..", false) << ref << " -> " << c;
    }
  }
}

}  // namespace
}  // namespace imdial
