// The OG pipeline. This is the one translation unit with PCL's heavy templates
// (SACSegmentation), so the rest of grasp/ compiles without them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "imdial/grasp/og.h"

namespace imdial::grasp {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// RANSAC plane over the given points. `axis` non-zero: PERPENDICULAR_PLANE within eps.
std::optional<Plane> sac_plane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& pts, double threshold, int iterations,
                               const Eigen::Vector3d& axis, double eps_rad, std::vector<int>* inliers = nullptr) {
  if (pts->size() < 3) return std::nullopt;
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(axis.isZero() ? pcl::SACMODEL_PLANE : pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(threshold);
  seg.setMaxIterations(iterations);
  if (!axis.isZero()) {
    seg.setAxis(axis.normalized().cast<float>());
    seg.setEpsAngle(eps_rad);
  }
  seg.setInputCloud(pts);
  pcl::PointIndices idx;
  pcl::ModelCoefficients coef;
  seg.segment(idx, coef);
  if (idx.indices.size() < 3 || coef.values.size() != 4) return std::nullopt;
  Plane p;
  p.normal = Eigen::Vector3d(coef.values[0], coef.values[1], coef.values[2]);
  const double norm = p.normal.norm();
  if (!(norm > 0)) return std::nullopt;
  p.normal /= norm;
  p.d = coef.values[3] / norm;
  if (p.d < 0) {  // camera on the positive side
    p.normal = -p.normal;
    p.d = -p.d;
  }
  if (inliers) *inliers = std::move(idx.indices);
  return p;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr grid_points(const OrganizedCloud& c, int stride) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  const int w = c.organized() ? c.width : static_cast<int>(c.size());
  const int h = c.organized() ? c.height : 1;
  for (int v = 0; v < h; v += (c.organized() ? stride : 1))
    for (int u = 0; u < w; u += stride) {
      const auto& p = c.points[static_cast<std::size_t>(v) * w + u];
      if (std::isfinite(p.z()) && std::isfinite(p.x()) && std::isfinite(p.y())) out->push_back({p.x(), p.y(), p.z()});
    }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

OgResult fail(OgResult r, Failure f, std::string detail) {
  r.failure = f;
  r.detail = std::move(detail);
  return r;
}

struct BoxPoints {
  std::vector<std::uint32_t> index;
  std::vector<Eigen::Vector3d> point;
};

BoxPoints collect(const OrganizedCloud& c, const PixelRect& rect) {
  BoxPoints b;
  b.index.reserve(rect.area());
  b.point.reserve(rect.area());
  for (int v = rect.v0; v < rect.v1; ++v)
    for (int u = rect.u0; u < rect.u1; ++u) {
      const std::uint32_t i = static_cast<std::uint32_t>(v) * c.width + u;
      const auto& p = c.points[i];
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) continue;
      b.index.push_back(i);
      b.point.push_back(p.cast<double>());
    }
  return b;
}

// Grasp point and pose from the kept points, in the table frame.
void grasp_from_points(OgResult& r, const std::vector<Eigen::Vector3d>& pts, const OgParams& prm) {
  const Eigen::Matrix3d R = table_from_camera(r.table);  // rows: ex, ey, n
  std::vector<Eigen::Vector2d> q(pts.size());
  std::vector<double> h(pts.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d t = R * pts[i];
    q[i] = t.head<2>();
    h[i] = r.table.signed_distance(pts[i]);
    mean += q[i];
  }
  mean /= static_cast<double>(q.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : q) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(q.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Eigen::Vector2d minor = es.eigenvectors().col(0), major = es.eigenvectors().col(1);
  const double l2 = std::max(es.eigenvalues()(0), 0.0), l1 = std::max(es.eigenvalues()(1), 0.0);
  std::vector<double> a(q.size()), b(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    a[i] = major.dot(q[i]);
    b[i] = minor.dot(q[i]);
  }
  const double qa0 = quantile(a, prm.extent_quantile), qa1 = quantile(a, 1 - prm.extent_quantile);
  const double qb0 = quantile(b, prm.extent_quantile), qb1 = quantile(b, 1 - prm.extent_quantile);
  const Eigen::Vector2d centre = major * (qa0 + qa1) / 2 + minor * (qb0 + qb1) / 2;
  r.height = std::max(0.0, quantile(h, prm.height_quantile));
  // A point with table-frame (x, y) on the plane is x ex + y ey - d n; raise it by height / 2.
  const Eigen::Vector3d ex = R.row(0).transpose(), ey = R.row(1).transpose(), n = r.table.normal;
  r.grasp_point = centre.x() * ex + centre.y() * ey + (r.height / 2 - r.table.d) * n;

  GraspPose& g = r.pose;
  g.position = r.grasp_point;
  g.approach = -n;
  Eigen::Vector2d m = minor;
  double yaw = std::atan2(m.y(), m.x());
  if (yaw <= -M_PI / 2) yaw += M_PI, m = -m;
  if (yaw > M_PI / 2) yaw -= M_PI, m = -m;
  g.closing = (m.x() * ex + m.y() * ey).normalized();
  g.yaw = yaw;
  g.axis_ratio = l2 > 0 ? l1 / l2 : std::numeric_limits<double>::infinity();
  g.yaw_defined = g.axis_ratio >= prm.yaw_ratio_min;
  g.width = (qb1 - qb0) + prm.finger_margin;
  Eigen::Matrix3d rot;
  rot.col(0) = g.closing;
  rot.col(2) = g.approach;
  rot.col(1) = g.approach.cross(g.closing);
  g.orientation = Eigen::Quaterniond(rot).normalized();
}

}  // namespace

Status TableParams::check() const {
  if (!(threshold > 0)) return make_error("must be > 0 (PCL's default 0 makes every fit fail)", "plane_threshold");
  if (max_iterations < 1) return make_error("must be >= 1", "plane_iterations");
  if (stride < 1) return make_error("must be >= 1", "plane_stride");
  if (!(eps_angle_deg > 0 && eps_angle_deg < 90)) return make_error("must be in (0, 90)", "plane_eps_deg");
  if (axis && !(axis->norm() > 0)) return make_error("must be non-zero", "table_axis");
  return Status{};
}

Status OgParams::check() const {
  if (auto s = table.check(); !s) return s;
  if (!(voxel > 0)) return make_error("must be > 0", "voxel");
  if (!(cluster_tolerance > 0)) return make_error("must be > 0", "cluster_tolerance");
  if (min_cluster_voxels < 1) return make_error("must be >= 1", "min_cluster_voxels");
  if (!(max_opening > 0)) return make_error("must be > 0", "max_opening");
  if (!(finger_margin >= 0)) return make_error("must be >= 0", "finger_margin");
  if (!(height_quantile > 0 && height_quantile <= 1)) return make_error("must be in (0, 1]", "height_quantile");
  if (!(extent_quantile >= 0 && extent_quantile < 0.5)) return make_error("must be in [0, 0.5)", "extent_quantile");
  return Status{};
}

std::string_view to_string(Failure f) {
  switch (f) {
    case Failure::kNone: return "none";
    case Failure::kEmptyBox: return "empty_box";
    case Failure::kNoValidPoints: return "no_valid_points";
    case Failure::kNoTable: return "no_table";
    case Failure::kNothingAboveTable: return "nothing_above_table";
    case Failure::kNoCluster: return "no_cluster";
    case Failure::kTooWide: return "too_wide";
  }
  return "?";
}

PixelRect pixel_rect(const Box& box, int width, int height) {
  PixelRect r;
  const Box b = clip(box, Size{width, height});
  if (!b.proper()) return r;
  // pixel u is inside when x1 <= u + 0.5 < x2
  r.u0 = std::max(0, static_cast<int>(std::ceil(b.x1 - 0.5)));
  r.u1 = std::min(width, static_cast<int>(std::ceil(b.x2 - 0.5)));
  r.v0 = std::max(0, static_cast<int>(std::ceil(b.y1 - 0.5)));
  r.v1 = std::min(height, static_cast<int>(std::ceil(b.y2 - 0.5)));
  return r;
}

Eigen::Matrix3d table_from_camera(const Plane& table) {
  const Eigen::Vector3d n = table.normal.normalized();
  Eigen::Vector3d ex = Eigen::Vector3d::UnitX() - n.x() * n;
  if (ex.norm() < 1e-6) ex = Eigen::Vector3d::UnitY() - n.y() * n;
  ex.normalize();
  const Eigen::Vector3d ey = n.cross(ex);
  Eigen::Matrix3d R;
  R.row(0) = ex;
  R.row(1) = ey;
  R.row(2) = n;
  return R;
}

Result<Plane> fit_table(const OrganizedCloud& cloud, const TableParams& prm) {
  if (auto s = prm.check(); !s) return s.error();
  const double eps = prm.eps_angle_deg * M_PI / 180;
  Eigen::Vector3d axis = prm.axis.value_or(Eigen::Vector3d::Zero());
  if (axis.isZero()) {
    auto coarse = sac_plane(grid_points(cloud, prm.stride * 2), prm.threshold, prm.max_iterations, Eigen::Vector3d::Zero(), 0);
    if (!coarse) return make_error("no plane found in the frame (fewer than 3 valid points, or RANSAC failed)", "table");
    axis = coarse->normal;
  }
  auto plane = sac_plane(grid_points(cloud, prm.stride), prm.threshold, prm.max_iterations, axis, eps);
  if (!plane) return make_error("no plane within " + std::to_string(prm.eps_angle_deg) + " deg of the table axis", "table");
  return *plane;
}

OgResult run_og(const OrganizedCloud& cloud, const Box& box, const OgParams& prm) {
  const auto t0 = Clock::now();
  auto table = fit_table(cloud, prm.table);
  OgResult r;
  if (!table) {
    r = fail(r, Failure::kNoTable, table.error().message);
    const PixelRect rect = pixel_rect(box, cloud.width, cloud.height);
    r.box_pixels = rect.area();
    r.time_ms = ms_since(t0);
    return r;
  }
  r = run_og(cloud, box, *table, prm);
  r.time_ms = ms_since(t0);
  return r;
}

// The first steps of both pipelines: the box's pixels, then its valid points. False (with r's
// failure set) when the box misses the image or holds no valid depth.
static bool valid_points_in_box(const OrganizedCloud& cloud, const Box& box, OgResult& r, PixelRect& rect, BoxPoints& bp) {
  rect = pixel_rect(box, cloud.width, cloud.height);
  r.box_pixels = rect.area();
  if (rect.empty()) {
    r = fail(r, Failure::kEmptyBox, "the box " + to_string(box) + " does not overlap the image");
    return false;
  }
  bp = collect(cloud, rect);
  r.valid_points = bp.point.size();
  if (bp.point.empty()) {
    r = fail(r, Failure::kNoValidPoints, "no valid depth in the box");
    return false;
  }
  return true;
}

OgResult run_og(const OrganizedCloud& cloud, const Box& box, const Plane& table, const OgParams& prm) {
  const auto t0 = Clock::now();
  OgResult r;
  r.table = table;
  auto done = [&](OgResult x) {
    x.time_ms = ms_since(t0);
    return x;
  };
  PixelRect rect;
  BoxPoints bp;
  if (!valid_points_in_box(cloud, box, r, rect, bp)) return done(r);

  // Remove the table (and anything below it).
  BoxPoints above;
  for (std::size_t i = 0; i < bp.point.size(); ++i) {
    if (table.signed_distance(bp.point[i]) > prm.above_table) {
      above.index.push_back(bp.index[i]);
      above.point.push_back(bp.point[i]);
    }
  }
  r.plane_points = r.valid_points - above.point.size();
  r.above_table = above.point.size();
  if (above.point.empty()) return done(fail(r, Failure::kNothingAboveTable, "every valid point is on or below the table"));

  std::vector<std::size_t> keep;  // into `above`
  if (!prm.cluster) {
    keep.resize(above.point.size());
    std::iota(keep.begin(), keep.end(), 0);
    r.clusters = 1;
  } else {
    // Voxel grid with the point -> voxel map kept, so clusters map back to pixels.
    std::unordered_map<std::uint64_t, std::uint32_t> voxel_of_key;
    std::vector<std::uint32_t> voxel_of_point(above.point.size());
    std::vector<Eigen::Vector3d> sum;
    std::vector<int> count;
    const double inv = 1.0 / prm.voxel;
    for (std::size_t i = 0; i < above.point.size(); ++i) {
      const Eigen::Vector3d& p = above.point[i];
      const auto kx = static_cast<std::int64_t>(std::floor(p.x() * inv)) & 0x1fffff;
      const auto ky = static_cast<std::int64_t>(std::floor(p.y() * inv)) & 0x1fffff;
      const auto kz = static_cast<std::int64_t>(std::floor(p.z() * inv)) & 0x1fffff;
      const std::uint64_t key = (static_cast<std::uint64_t>(kx) << 42) | (static_cast<std::uint64_t>(ky) << 21) | static_cast<std::uint64_t>(kz);
      auto [it, fresh] = voxel_of_key.try_emplace(key, static_cast<std::uint32_t>(sum.size()));
      if (fresh) {
        sum.push_back(Eigen::Vector3d::Zero());
        count.push_back(0);
      }
      sum[it->second] += p;
      ++count[it->second];
      voxel_of_point[i] = it->second;
    }
    // Euclidean clustering of the voxel centres: two voxels are linked when they are grid
    // neighbours (26-neighbourhood) and their centres are within cluster_tolerance. A hash-grid
    // neighbour search instead of PCL's kd-tree EuclideanClusterExtraction, which took 20-30 ms
    // on the same voxels here (grasp/README.md).
    const std::size_t nv = sum.size();
    std::vector<Eigen::Vector3d> centre(nv);
    for (std::size_t k = 0; k < nv; ++k) centre[k] = sum[k] / count[k];
    std::vector<std::uint32_t> parent(nv);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    const double tol2 = prm.cluster_tolerance * prm.cluster_tolerance;
    for (const auto& [key, k] : voxel_of_key) {
      const std::int64_t kx = (key >> 42) & 0x1fffff, ky = (key >> 21) & 0x1fffff, kz = key & 0x1fffff;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            if (dx < 0 || (dx == 0 && (dy < 0 || (dy == 0 && dz <= 0)))) continue;  // each pair once
            const std::uint64_t nk = (static_cast<std::uint64_t>((kx + dx) & 0x1fffff) << 42) |
                                     (static_cast<std::uint64_t>((ky + dy) & 0x1fffff) << 21) |
                                     static_cast<std::uint64_t>((kz + dz) & 0x1fffff);
            auto it = voxel_of_key.find(nk);
            if (it == voxel_of_key.end() || (centre[k] - centre[it->second]).squaredNorm() > tol2) continue;
            const auto a = find(k), b = find(it->second);
            if (a != b) parent[a] = b;
          }
    }
    std::vector<int> root_cluster(nv, -1), cluster_of_voxel(nv, -1);
    std::vector<int> voxels_in;
    for (std::size_t k = 0; k < nv; ++k) {
      const auto root = find(static_cast<std::uint32_t>(k));
      if (root_cluster[root] < 0) {
        root_cluster[root] = static_cast<int>(voxels_in.size());
        voxels_in.push_back(0);
      }
      cluster_of_voxel[k] = root_cluster[root];
      ++voxels_in[cluster_of_voxel[k]];
    }
    // Drop clusters below min_cluster_voxels; renumber the rest.
    std::vector<int> renum(voxels_in.size(), -1);
    int nclusters = 0;
    for (std::size_t c = 0; c < voxels_in.size(); ++c)
      if (voxels_in[c] >= prm.min_cluster_voxels) renum[c] = nclusters++;
    for (auto& c : cluster_of_voxel) c = renum[c];
    r.clusters = static_cast<std::size_t>(nclusters);
    if (nclusters == 0)
      return done(fail(r, Failure::kNoCluster, "no cluster of at least " + std::to_string(prm.min_cluster_voxels) + " voxels"));
    // Score each cluster by how well its pixels explain the box.
    struct Stat {
      int u0 = INT32_MAX, v0 = INT32_MAX, u1 = -1, v1 = -1;
      std::size_t n = 0;
    };
    std::vector<Stat> st(static_cast<std::size_t>(nclusters));
    for (std::size_t i = 0; i < above.point.size(); ++i) {
      const int c = cluster_of_voxel[voxel_of_point[i]];
      if (c < 0) continue;
      const int u = static_cast<int>(above.index[i] % cloud.width), v = static_cast<int>(above.index[i] / cloud.width);
      Stat& s = st[c];
      s.u0 = std::min(s.u0, u), s.v0 = std::min(s.v0, v), s.u1 = std::max(s.u1, u + 1), s.v1 = std::max(s.v1, v + 1);
      ++s.n;
    }
    const Box pixels{double(rect.u0), double(rect.v0), double(rect.u1), double(rect.v1)};
    int best = -1;
    double best_score = -1;
    for (std::size_t c = 0; c < st.size(); ++c) {
      const Box cb{double(st[c].u0), double(st[c].v0), double(st[c].u1), double(st[c].v1)};
      const double score = iou(cb, pixels) + static_cast<double>(st[c].n) / above.point.size();
      if (score > best_score) best_score = score, best = static_cast<int>(c);
    }
    // Fragments of the target (split by holes or an occluder) lie inside the box; other objects
    // enter it across its border. Also keep clusters that stay clear of the border.
    std::vector<char> take(st.size(), 0);
    take[best] = 1;
    const int m = prm.fragment_border_px;
    for (std::size_t c = 0; c < st.size(); ++c)
      if (m > 0 && st[c].u0 >= rect.u0 + m && st[c].v0 >= rect.v0 + m && st[c].u1 <= rect.u1 - m && st[c].v1 <= rect.v1 - m &&
          st[c].n * 10 >= st[best].n)
        take[c] = 1;
    for (std::size_t i = 0; i < above.point.size(); ++i) {
      const int c = cluster_of_voxel[voxel_of_point[i]];
      if (c >= 0 && take[c]) keep.push_back(i);
    }
  }

  std::vector<Eigen::Vector3d> pts;
  pts.reserve(keep.size());
  r.kept.reserve(keep.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i : keep) {
    pts.push_back(above.point[i]);
    r.kept.push_back(above.index[i]);
    mean += above.point[i];
  }
  r.centroid = mean / static_cast<double>(pts.size());
  grasp_from_points(r, pts, prm);
  if (r.pose.width > prm.max_opening) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "object is %.0f mm wide across the gripper (+%.0f mm margin), the gripper opens %.0f mm",
                  (r.pose.width - prm.finger_margin) * 1000, prm.finger_margin * 1000, prm.max_opening * 1000);
    return done(fail(r, Failure::kTooWide, buf));
  }
  return done(r);
}

OgResult run_paper_rule(const OrganizedCloud& cloud, const Box& box, const PaperParams& prm) {
  const auto t0 = Clock::now();
  OgResult r;
  auto done = [&](OgResult x) {
    x.time_ms = ms_since(t0);
    return x;
  };
  PixelRect rect;
  BoxPoints bp;
  if (!valid_points_in_box(cloud, box, r, rect, bp)) return done(r);
  auto pts = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pts->reserve(bp.point.size());
  for (const auto& p : bp.point) pts->push_back({float(p.x()), float(p.y()), float(p.z())});
  std::vector<int> inliers;
  auto plane = sac_plane(pts, prm.threshold, prm.max_iterations, Eigen::Vector3d::Zero(), 0, &inliers);
  std::vector<char> is_plane(bp.point.size(), 0);
  if (plane) {
    r.table = *plane;
    for (int i : inliers) is_plane[i] = 1;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < bp.point.size(); ++i) {
    if (is_plane[i]) continue;
    r.kept.push_back(bp.index[i]);
    mean += bp.point[i];
  }
  r.plane_points = r.valid_points - r.kept.size();
  r.above_table = r.kept.size();
  if (r.kept.empty()) return done(fail(r, Failure::kNothingAboveTable, "every valid point is on the box's RANSAC plane"));
  r.centroid = r.grasp_point = mean / static_cast<double>(r.kept.size());
  r.clusters = 1;
  return done(r);
}

}  // namespace imdial::grasp
