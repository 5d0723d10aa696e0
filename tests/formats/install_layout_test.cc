// The run-time files are found relative to the program: this test binary (build/tests/formats/)
// finds the build tree's mirror of the install layout (formats/install_layout.h).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "imdial/formats/install_layout.h"

namespace imdial {
namespace {

namespace fs = std::filesystem;

TEST(InstallLayout, TheBuildTreeMirrorsTheInstalledFolders) {
  unsetenv("IMDIAL_DATA_DIR");
  unsetenv("IMDIAL_IMAGE_CODECS");
  const auto root = install_root();
  ASSERT_TRUE(root.has_value());
  EXPECT_TRUE(fs::exists(data_dir() / "labelstudio" / "imdial.xml")) << data_dir();
  EXPECT_TRUE(fs::exists(data_dir() / "words" / "yes.txt")) << data_dir();
  EXPECT_TRUE(fs::exists(data_dir() / "prompts" / "reference.json")) << data_dir();
  if (IMDIAL_TEST_WITH_ANNOTATOR) {  // -DIMDIAL_ANNOTATOR=OFF installs no page
    EXPECT_TRUE(fs::exists(share_dir() / "annotator" / "web" / "index.html")) << share_dir();
  } else {
    EXPECT_FALSE(fs::exists(share_dir() / "annotator")) << share_dir();
  }
  EXPECT_TRUE(fs::exists(image_codecs_module())) << image_codecs_module();
  // The program's own folder is below the root it found (bin/ installed; tests/formats/ here).
  const auto dir = program_dir();
  ASSERT_TRUE(dir.has_value());
  EXPECT_FALSE(fs::relative(*dir, *root).empty());
  EXPECT_NE(fs::relative(*dir, *root).begin()->string(), "..");
}

TEST(InstallLayout, TheEnvironmentOverridesEachLookup) {
  ASSERT_EQ(setenv("IMDIAL_DATA_DIR", "elsewhere/data", 1), 0);
  ASSERT_EQ(setenv("IMDIAL_IMAGE_CODECS", "elsewhere/codecs.so", 1), 0);
  EXPECT_EQ(data_dir(), fs::path("elsewhere/data"));
  EXPECT_EQ(image_codecs_module(), fs::path("elsewhere/codecs.so"));
  unsetenv("IMDIAL_DATA_DIR");
  unsetenv("IMDIAL_IMAGE_CODECS");
  EXPECT_NE(data_dir(), fs::path("elsewhere/data"));
}

}  // namespace
}  // namespace imdial
