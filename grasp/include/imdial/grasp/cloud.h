// Organized point clouds as grasp/ uses them, and the two ways in: PCD files and 16-bit depth
// PNGs with pinhole intrinsics. Plain structs and Eigen only: PCL stays inside grasp/src.
//
// Frames: points are in the camera frame (point_in_camera), x right, y down, z forward (metres),
// pixel (u, v) = column, row; index = v * width + u. Invalid pixels keep their slot with NaN xyz.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "imdial/formats/error.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/record.h"

namespace imdial::grasp {

struct OrganizedCloud {
  int width = 0;
  int height = 0;                                  // 1 = unorganized
  std::vector<Eigen::Vector3f> points;             // width * height, NaN = invalid
  std::vector<std::array<std::uint8_t, 3>> colors; // empty, or width * height (r, g, b)
  std::vector<std::uint32_t> labels;               // empty, or width * height

  std::size_t size() const { return points.size(); }
  bool organized() const { return height > 1; }
  bool has_colors() const { return !colors.empty(); }
  bool has_labels() const { return !labels.empty(); }
  bool valid(std::size_t i) const { return std::isfinite(points[i].z()); }
  std::size_t valid_count() const;
};

// RealSense D435 defaults for depth aligned to the 640x480 colour stream: fx = fy = 615,
// cx = 320, cy = 240 (the middle of the reported factory values 607-617 / 314-324 / 238-241),
// 1 depth unit = 1 mm (Z16, get_depth_scale() = 0.001), 0 = invalid. Real recordings should
// carry their own intrinsics (camera_info, rs-enumerate-devices -c) in the record's cloud.
inline constexpr Intrinsics kD435Intrinsics{615.0, 615.0, 320.0, 240.0};
inline constexpr double kD435DepthScale = 0.001;
inline constexpr int kD435Width = 640;
inline constexpr int kD435Height = 480;

// ---- PCD v0.7 -------------------------------------------------------------------------------
// Read by our own parser (PCL 1.13's loader segfaults on empty or header-less files, allocates
// whatever POINTS claims and accepts clouds without x/y/z). Supported: DATA ascii | binary |
// binary_compressed; fields x y z (F 4, required), rgb / rgba (packed 4 bytes, F or U), label
// (U/I, 1/2/4 bytes); other fields are skipped. Errors are one line naming the file, the header
// line or byte offset, and the field.
enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };
Result<PcdEncoding> parse_pcd_encoding(std::string_view text);
std::string_view to_string(PcdEncoding encoding);

struct PcdReadLimits {
  std::uint64_t max_points = 50'000'000;  // refuse larger headers before allocating anything
};

// `bytes` is the whole file; `name` only labels errors.
Result<OrganizedCloud> parse_pcd(std::string_view bytes, std::string_view name, const PcdReadLimits& limits = {});
Result<OrganizedCloud> read_pcd(const std::filesystem::path& path, const PcdReadLimits& limits = {});

// Writes x y z [rgb] [label] in the given encoding (PCL-compatible; binary_compressed uses LZF
// with PCL's per-field planes). Atomic.
std::string format_pcd(const OrganizedCloud& cloud, PcdEncoding encoding);
Status write_pcd(const std::filesystem::path& path, const OrganizedCloud& cloud, PcdEncoding encoding);

// ---- Depth PNG ------------------------------------------------------------------------------
// A 16-bit single-channel PNG (0 = invalid) to an organized cloud: z = d * depth_scale,
// x = (u - cx) z / fx, y = (v - cy) z / fy. `color_image` (optional, same size) fills colours.
Result<OrganizedCloud> read_depth_png(const std::filesystem::path& path, const Intrinsics& intrinsics,
                                      double depth_scale, const std::filesystem::path& color_image = {});
// The same from depth values already in memory (row-major, width * height).
OrganizedCloud cloud_from_depth(const std::vector<std::uint16_t>& depth, int width, int height,
                                const Intrinsics& intrinsics, double depth_scale);

// A record's cloud (CloudRef), relative paths resolved against the dataset file's folder, or
// under roots.clouds / roots.images (--cloud-root, --image-root).
Result<OrganizedCloud> load_cloud(const CloudRef& ref, const std::filesystem::path& dataset_file,
                                  const std::filesystem::path& color_image = {}, const MediaRoots& roots = {});

// Pinhole intrinsics of an organized cloud, by least squares on u = fx x/z + cx and v = fy y/z + cy
// over its valid points (clouds from PCD files carry none). Unset when too few points.
std::optional<Intrinsics> estimate_intrinsics(const OrganizedCloud& cloud);

// Pixel of a camera-frame point (no distortion).
Eigen::Vector2d project(const Eigen::Vector3d& point_in_camera, const Intrinsics& intrinsics);

}  // namespace imdial::grasp
