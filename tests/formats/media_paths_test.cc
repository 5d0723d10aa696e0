// Where a record's files resolve (the dataset's folder, or --image-root / --cloud-root), the
// error of a missing one, and relocate_dataset re-basing paths for a new place.
#include "imdial/formats/media_paths.h"

#include <gtest/gtest.h>

#include "imdial/formats/imdial_io.h"
#include "support/test_support.h"

namespace imdial {
namespace {

namespace fs = std::filesystem;

Record record_with(const std::string& image, const std::string& cloud) {
  Record r;
  r.id = "r1";
  r.split = Split::kVal;
  r.image = {image, 640, 480, ""};
  if (!cloud.empty()) r.cloud = CloudRef{cloud, CloudFormat::kPcd, std::nullopt, std::nullopt};
  r.regions = {{{10, 20, 110, 220}, "can", {}}};
  r.utterance = "I am thirsty";
  r.candidates = {0};
  return r;
}

MediaRoots roots(const fs::path& images, const fs::path& clouds = {}) {
  MediaRoots r;
  r.images = images;
  r.clouds = clouds;
  return r;
}

TEST(MediaPaths, RelativeToTheDatasetOrUnderTheRoots) {
  const fs::path data = fs::path("a") / "b" / "d.jsonl";
  EXPECT_EQ(image_path(data, "images/x.png"), fs::path("a") / "b" / "images/x.png");
  EXPECT_EQ(image_path(data, "images/x.png", roots("new")), fs::path("new") / "images/x.png");
  EXPECT_EQ(image_path(data, "/abs/x.png", roots("new")), fs::path("/abs/x.png"));
  // Clouds follow the image root unless they have their own.
  EXPECT_EQ(cloud_path(data, "scenes/x.pcd", roots("new")), fs::path("new") / "scenes/x.pcd");
  EXPECT_EQ(cloud_path(data, "scenes/x.pcd", roots("new", "pcd")), fs::path("pcd") / "scenes/x.pcd");
  EXPECT_EQ(cloud_path(data, "scenes/x.pcd"), fs::path("a") / "b" / "scenes/x.pcd");
}

TEST(MediaPaths, AMissingFileNamesTheRecordThePathAndTheWayOut) {
  testing::TempDir dir;
  const fs::path data = dir / "d.jsonl";
  const Record r = record_with("images/x.png", "scenes/x.pcd");
  auto missing = check_image_file(data, r, {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().str(), "image.file: record 'r1': image 'images/x.png' not found at " +
                                       (dir / "images/x.png").string() +
                                       " (relative paths are relative to the dataset's folder: give --image-root DIR "
                                       "where they are now, or rewrite them with `imdial relocate`)");
  auto under_root = check_image_file(data, r, roots(dir / "elsewhere"));
  ASSERT_FALSE(under_root.ok());
  EXPECT_EQ(under_root.error().message, "record 'r1': image 'images/x.png' not found at " +
                                            (dir / "elsewhere" / "images/x.png").string() + " (under --image-root)");
  auto cloud = check_cloud_file(data, r, {});
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().field, "cloud.file");
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "scenes");
  testing::spit(dir / "images" / "x.png", "png");
  testing::spit(dir / "scenes" / "x.pcd", "pcd");
  EXPECT_TRUE(check_image_file(data, r, {}).ok());
  EXPECT_TRUE(check_cloud_file(data, r, {}).ok());
  EXPECT_TRUE(check_cloud_file(data, record_with("images/x.png", ""), {}).ok());  // no cloud, nothing to find
}

TEST(MediaPaths, PathFromIsRelativeWhereItCanBe) {
  EXPECT_EQ(path_from("out", "images/x.png"), "../images/x.png");
  EXPECT_EQ(path_from("a/b", "a/c/x.png"), "../c/x.png");
  EXPECT_EQ(path_from("", "x.png"), "x.png");
}

// A folder reached through a symlink: ".." climbs the real folder's parents when the path is
// opened, so the relative path is made from the real folder (lexically it would not open).
TEST(MediaPaths, PathFromAFolderBehindASymlinkOpens) {
  testing::TempDir dir;
  fs::create_directories(dir / "real" / "a" / "b");
  fs::create_directories(dir / "images");
  testing::spit(dir / "images" / "x.png", "png");
  fs::create_directory_symlink("real/a/b", dir / "link");
  const std::string rel = path_from(dir / "link", dir / "images" / "x.png");
  EXPECT_EQ(rel, "../../../images/x.png");
  EXPECT_TRUE(fs::is_regular_file(dir / "link" / rel));
  EXPECT_EQ(real_path(dir / "link" / ".." / "x"), real_path(dir / "real" / "a" / "x"));
  // rebase_path through it: the record written into the linked folder still finds its image.
  testing::spit(dir / "d.jsonl", "");
  const std::string moved = rebase_path(dir / "d.jsonl", dir / "link" / "d2.jsonl", "images/x.png");
  EXPECT_TRUE(fs::is_regular_file(dir / "link" / moved)) << moved;
}

TEST(MediaPaths, RelocateRebasesEveryRelativePathAndRefusesMissingFiles) {
  testing::TempDir dir;
  fs::create_directories(dir / "old" / "images");
  fs::create_directories(dir / "old" / "scenes");
  testing::spit(dir / "old" / "images" / "x.png", "png");
  testing::spit(dir / "old" / "scenes" / "x.pcd", "pcd");
  std::vector<Record> records = {record_with("images/x.png", "scenes/x.pcd"), record_with("/abs/y.png", "")};
  records[1].id = "r2";
  ASSERT_TRUE(write_imdial_file(dir / "old" / "d.jsonl", records).ok());
  fs::create_directories(dir / "new" / "deeper");
  // r2's absolute image does not exist: nothing is written, the error names its line.
  auto errors = relocate_dataset({dir / "old" / "d.jsonl", dir / "new" / "deeper" / "d.jsonl", {}});
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].line, 2);
  EXPECT_EQ(errors[0].field, "image.file");
  EXPECT_FALSE(fs::exists(dir / "new" / "deeper" / "d.jsonl"));
  records.pop_back();
  ASSERT_TRUE(write_imdial_file(dir / "old" / "d.jsonl", records).ok());
  std::size_t n = 0;
  errors = relocate_dataset({dir / "old" / "d.jsonl", dir / "new" / "deeper" / "d.jsonl", {}}, &n);
  ASSERT_TRUE(errors.empty()) << errors[0].str();
  EXPECT_EQ(n, 1u);
  LoadedDataset moved = read_imdial_file(dir / "new" / "deeper" / "d.jsonl");
  ASSERT_TRUE(moved.ok());
  EXPECT_EQ(moved.records[0].image.file, "../../old/images/x.png");
  EXPECT_EQ(moved.records[0].cloud->file, "../../old/scenes/x.pcd");
  EXPECT_TRUE(check_image_file(dir / "new" / "deeper" / "d.jsonl", moved.records[0], {}).ok());
  // A dataset copied away from its files: --image-root says where the paths start now.
  fs::copy_file(dir / "old" / "d.jsonl", dir / "new" / "copy.jsonl");
  EXPECT_EQ(relocate_dataset({dir / "new" / "copy.jsonl", dir / "new" / "fixed.jsonl", {}}).size(), 1u);
  errors = relocate_dataset({dir / "new" / "copy.jsonl", dir / "new" / "fixed.jsonl", roots(dir / "old")});
  ASSERT_TRUE(errors.empty()) << errors[0].str();
  EXPECT_EQ(read_imdial_file(dir / "new" / "fixed.jsonl").records[0].image.file, "../old/images/x.png");
}

}  // namespace
}  // namespace imdial
