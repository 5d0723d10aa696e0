// Depth PNG -> organized cloud, and a record's CloudRef -> cloud.
#include <limits>

#include <opencv2/imgcodecs.hpp>

#include "imdial/formats/image_codecs.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/grasp/cloud.h"

namespace imdial::grasp {

OrganizedCloud cloud_from_depth(const std::vector<std::uint16_t>& depth, int width, int height,
                                const Intrinsics& k, double depth_scale) {
  OrganizedCloud c;
  c.width = width;
  c.height = height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.points.assign(static_cast<std::size_t>(width) * height, Eigen::Vector3f::Constant(nan));
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * width + u;
      if (depth[i] == 0) continue;
      const double z = depth[i] * depth_scale;
      c.points[i] = Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z).cast<float>();
    }
  return c;
}

Result<OrganizedCloud> read_depth_png(const std::filesystem::path& path, const Intrinsics& k, double depth_scale,
                                      const std::filesystem::path& color_image) {
  auto err = [&](std::string field, std::string msg) {
    return file_error(path.string(), std::move(msg), std::move(field));
  };
  if (auto s = check_intrinsics(k); !s) return err("intrinsics", s.error().message);
  if (!(depth_scale > 0)) return err("depth_scale", "must be positive");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return err("", "cannot open file");
  cv::Mat m = image_codecs::imread(path.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (m.empty()) return err("", "not a readable PNG image");
  if (m.type() != CV_16UC1) return err("depth", "expected a 16-bit single-channel PNG (Z16), got an 8-bit image");
  std::vector<std::uint16_t> d(m.total());
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u) d[static_cast<std::size_t>(v) * m.cols + u] = m.at<std::uint16_t>(v, u);
  OrganizedCloud c = cloud_from_depth(d, m.cols, m.rows, k, depth_scale);
  if (!color_image.empty()) {
    cv::Mat rgb = image_codecs::imread(color_image.string(), cv::IMREAD_COLOR);
    if (rgb.empty()) {
      Error e = make_error("not a readable image", "color");
      e.file = color_image.string();
      return e;
    }
    if (rgb.cols != m.cols || rgb.rows != m.rows) {
      Error e = make_error("colour image is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) + ", depth is " +
                               std::to_string(m.cols) + "x" + std::to_string(m.rows),
                           "color");
      e.file = color_image.string();
      return e;
    }
    c.colors.resize(c.size());
    for (int v = 0; v < m.rows; ++v)
      for (int u = 0; u < m.cols; ++u) {
        const auto& px = rgb.at<cv::Vec3b>(v, u);
        c.colors[static_cast<std::size_t>(v) * m.cols + u] = {px[2], px[1], px[0]};
      }
  }
  return c;
}

Result<OrganizedCloud> load_cloud(const CloudRef& ref, const std::filesystem::path& dataset_file,
                                  const std::filesystem::path& color_image, const MediaRoots& roots) {
  const auto path = cloud_path(dataset_file, ref.file, roots);
  if (ref.format == CloudFormat::kPcd) return read_pcd(path);
  if (!ref.intrinsics || !ref.depth_scale) {
    Error e = make_error("depth16-png needs intrinsics and depth_scale", "cloud");
    e.file = dataset_file.string();
    return e;
  }
  return read_depth_png(path, *ref.intrinsics, *ref.depth_scale, color_image);
}

// Pinhole intrinsics of an organized cloud, by least squares on u = fx x/z + cx (and v).
std::optional<Intrinsics> estimate_intrinsics(const OrganizedCloud& c) {
  if (!c.organized()) return std::nullopt;
  double sx = 0, sxx = 0, su = 0, sxu = 0, sy = 0, syy = 0, sv = 0, syv = 0;
  std::size_t n = 0;
  for (int v = 0; v < c.height; v += 4)
    for (int u = 0; u < c.width; u += 4) {
      const auto& p = c.points[static_cast<std::size_t>(v) * c.width + u];
      if (!std::isfinite(p.z()) || p.z() <= 0) continue;
      const double a = p.x() / p.z(), b = p.y() / p.z();
      sx += a, sxx += a * a, su += u, sxu += a * u, sy += b, syy += b * b, sv += v, syv += b * v;
      ++n;
    }
  if (n < 10) return std::nullopt;
  const double dx = n * sxx - sx * sx, dy = n * syy - sy * sy;
  if (std::abs(dx) < 1e-12 || std::abs(dy) < 1e-12) return std::nullopt;
  Intrinsics k;
  k.fx = (n * sxu - sx * su) / dx;
  k.cx = (su - k.fx * sx) / n;
  k.fy = (n * syv - sy * sv) / dy;
  k.cy = (sv - k.fy * sy) / n;
  return k;
}

Eigen::Vector2d project(const Eigen::Vector3d& p, const Intrinsics& k) {
  return {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
}

}  // namespace imdial::grasp
