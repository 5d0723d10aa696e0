// The OG pipeline. This is the one translation unit with PCL's heavy templates
// (SACSegmentation), so the rest of grasp/ compiles without them. SACSegmentation<PointXYZ> is
// instantiated here from its implementation header rather than taken from libpcl_segmentation:
// that library drags in pcl_features and pcl_filters, whose loading cost ~75 ms at the start of
// every imdial command; the RANSAC models themselves still come from libpcl_sample_consensus.
// Not in the sanitizer build (IMDIAL_PCL_SEGMENTATION_LIBRARY): under AddressSanitizer Eigen
// switches to its own aligned allocator, which cannot free what the uninstrumented PCL libraries
// allocated with malloc, so there the whole class comes from libpcl_segmentation, as before.
#include <algorithm>
#include <array>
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
#if !IMDIAL_PCL_SEGMENTATION_LIBRARY
#include <pcl/segmentation/impl/sac_segmentation.hpp>
#endif

#include "imdial/grasp/og.h"
#include "imdial/formats/union_find.h"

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

// Step 4: segmentation of the box's above-table points and the choice of the clusters that
// explain the box. `above` holds the box's above-table points; returns indices into it.
struct Selection {
  std::vector<std::size_t> keep;
  std::size_t clusters = 0;
};

std::uint64_t voxel_key(std::int64_t kx, std::int64_t ky, std::int64_t kz) {
  return (static_cast<std::uint64_t>(kx & 0x1fffff) << 42) | (static_cast<std::uint64_t>(ky & 0x1fffff) << 21) |
         static_cast<std::uint64_t>(kz & 0x1fffff);
}

Selection segment_and_select(const OrganizedCloud& cloud, const PixelRect& rect, const BoxPoints& above, const Plane& table,
                             const OgParams& prm) {
  Selection out;
  // The context ring: above-table points in a margin around the box. The target stops at the box
  // border; an occluder in front of it or a neighbour leaning into the box goes on beyond it.
  BoxPoints ring;
  const int mu = static_cast<int>(std::ceil(prm.context_margin * (rect.u1 - rect.u0)));
  const int mv = static_cast<int>(std::ceil(prm.context_margin * (rect.v1 - rect.v0)));
  if (mu > 0 || mv > 0) {
    const int U0 = std::max(0, rect.u0 - mu), U1 = std::min(cloud.width, rect.u1 + mu);
    const int V0 = std::max(0, rect.v0 - mv), V1 = std::min(cloud.height, rect.v1 + mv);
    for (int v = V0; v < V1; ++v)
      for (int u = U0; u < U1; ++u) {
        if (v >= rect.v0 && v < rect.v1 && u == rect.u0) {
          u = rect.u1 - 1;  // skip the box itself
          continue;
        }
        const std::uint32_t i = static_cast<std::uint32_t>(v) * cloud.width + u;
        const auto& p = cloud.points[i];
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) continue;
        const Eigen::Vector3d q = p.cast<double>();
        if (table.signed_distance(q) <= prm.above_table) continue;
        ring.index.push_back(i);
        ring.point.push_back(q);
      }
  }
  const std::size_t n_box = above.point.size(), n_all = n_box + ring.point.size();
  auto point = [&](std::size_t i) -> const Eigen::Vector3d& { return i < n_box ? above.point[i] : ring.point[i - n_box]; };

  // Voxel grid with the point -> voxel map kept, so clusters map back to pixels.
  std::unordered_map<std::uint64_t, std::uint32_t> voxel_of_key;
  voxel_of_key.reserve(n_all / 4 + 16);
  std::vector<std::uint32_t> voxel_of_point(n_all);
  std::vector<Eigen::Vector3d> sum;
  std::vector<std::uint32_t> n_in, n_out;  // points inside the box / in the ring
  std::vector<std::array<std::int64_t, 3>> cell;
  const double inv = 1.0 / prm.voxel;
  for (std::size_t i = 0; i < n_all; ++i) {
    const Eigen::Vector3d& p = point(i);
    const std::int64_t kx = static_cast<std::int64_t>(std::floor(p.x() * inv));
    const std::int64_t ky = static_cast<std::int64_t>(std::floor(p.y() * inv));
    const std::int64_t kz = static_cast<std::int64_t>(std::floor(p.z() * inv));
    auto [it, fresh] = voxel_of_key.try_emplace(voxel_key(kx, ky, kz), static_cast<std::uint32_t>(sum.size()));
    if (fresh) {
      sum.push_back(Eigen::Vector3d::Zero());
      n_in.push_back(0);
      n_out.push_back(0);
      cell.push_back({kx, ky, kz});
    }
    sum[it->second] += p;
    ++(i < n_box ? n_in : n_out)[it->second];
    voxel_of_point[i] = it->second;
  }
  const std::size_t nv = sum.size();
  std::vector<Eigen::Vector3d> centre(nv);
  for (std::size_t k = 0; k < nv; ++k) centre[k] = sum[k] / double(n_in[k] + n_out[k]);

  // Grid neighbours (26-neighbourhood, each pair once). A hash-grid search instead of PCL's
  // kd-tree EuclideanClusterExtraction, which took 20-30 ms on the same voxels here.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  pairs.reserve(nv * 6);
  for (std::size_t k = 0; k < nv; ++k) {
    const auto& c = cell[k];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx < 0 || (dx == 0 && (dy < 0 || (dy == 0 && dz <= 0)))) continue;
          auto it = voxel_of_key.find(voxel_key(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it != voxel_of_key.end()) pairs.emplace_back(static_cast<std::uint32_t>(k), it->second);
        }
  }

  // Concave creases. Voxel normals by PCA over the 3x3x3 neighbourhood, oriented towards the
  // camera; two neighbouring voxels whose normals differ by more than concave_angle_deg and turn
  // towards each other, (n_a - n_b) . (c_a - c_b) < 0, meet at a concave crease (a valley: where
  // a box stands on another or leans against it; the edges of one convex object are convex). Both
  // are marked: a band two voxels wide that cuts the surface along the crease. A single
  // pairwise link test is not enough, since the normals turn gradually across a crease and the
  // clusters leak around any gap in the cut.
  std::vector<char> crease(nv, 0);
  if (prm.concave_angle_deg > 0) {
    std::vector<Eigen::Vector3d> s1(nv, Eigen::Vector3d::Zero());
    std::vector<Eigen::Matrix3d> s2(nv, Eigen::Matrix3d::Zero());
    std::vector<int> cnt(nv, 1);  // the voxel itself, at offset 0
    for (const auto& [a, b] : pairs) {
      const Eigen::Vector3d d = centre[b] - centre[a];
      const Eigen::Matrix3d dd = d * d.transpose();
      s1[a] += d, s2[a] += dd, ++cnt[a];
      s1[b] -= d, s2[b] += dd, ++cnt[b];
    }
    std::vector<Eigen::Vector3d> normal(nv, Eigen::Vector3d::Zero());  // zero: too few neighbours
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    for (std::size_t k = 0; k < nv; ++k) {
      if (cnt[k] < 5) continue;
      const Eigen::Vector3d m = s1[k] / cnt[k];
      es.computeDirect(s2[k] / cnt[k] - m * m.transpose());
      normal[k] = es.eigenvectors().col(0);
      if (normal[k].dot(centre[k]) > 0) normal[k] = -normal[k];
    }
    const double cos_c = std::cos(prm.concave_angle_deg * M_PI / 180);
    for (const auto& [a, b] : pairs) {
      if (normal[a].isZero() || normal[b].isZero() || normal[a].dot(normal[b]) >= cos_c) continue;
      if ((normal[a] - normal[b]).dot(centre[a] - centre[b]) < 0) crease[a] = crease[b] = 1;
    }
  }
  // Links: grid neighbours with centres within cluster_tolerance. Clusters are formed from the
  // box's voxels off the creases; the crease and ring voxels are reached afterwards by growth.
  const double tol2 = prm.cluster_tolerance * prm.cluster_tolerance;
  UnionFind clusters(nv);
  std::vector<std::uint32_t> deg(nv + 1, 0), adj;  // adjacency of the links (CSR)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> links;
  links.reserve(pairs.size());
  for (const auto& [a, b] : pairs) {
    if ((centre[a] - centre[b]).squaredNorm() > tol2) continue;
    links.emplace_back(a, b);
    if (n_in[a] > 0 && n_in[b] > 0 && !crease[a] && !crease[b]) clusters.unite(a, b);
    ++deg[a + 1], ++deg[b + 1];
  }
  for (std::size_t k = 0; k < nv; ++k) deg[k + 1] += deg[k];
  adj.resize(deg[nv]);
  {
    std::vector<std::uint32_t> fill(deg.begin(), deg.end() - 1);
    for (const auto& [a, b] : links) adj[fill[a]++] = b, adj[fill[b]++] = a;
  }

  // Clusters of the box voxels; drop those below min_cluster_voxels.
  std::vector<int> cluster_of_voxel(nv, -1), root_cluster(nv, -1);
  std::vector<int> box_voxels;
  for (std::size_t k = 0; k < nv; ++k) {
    if (n_in[k] == 0 || crease[k]) continue;
    const auto root = clusters.find(static_cast<std::uint32_t>(k));
    if (root_cluster[root] < 0) {
      root_cluster[root] = static_cast<int>(box_voxels.size());
      box_voxels.push_back(0);
    }
    cluster_of_voxel[k] = root_cluster[root];
    ++box_voxels[cluster_of_voxel[k]];
  }
  std::vector<int> renum(box_voxels.size(), -1);
  int nclusters = 0;
  for (std::size_t c = 0; c < box_voxels.size(); ++c)
    if (box_voxels[c] >= prm.min_cluster_voxels) renum[c] = nclusters++;
  for (auto& c : cluster_of_voxel)
    if (c >= 0) c = renum[c];
  out.clusters = static_cast<std::size_t>(nclusters);
  if (nclusters == 0) return out;

  // Grow the clusters into the ring along the links (breadth first, the first to arrive owns a
  // voxel), so that each cluster's continuation outside the box is measured without merging.
  std::vector<std::uint32_t> queue;
  for (std::size_t k = 0; k < nv; ++k)
    if (cluster_of_voxel[k] >= 0) queue.push_back(static_cast<std::uint32_t>(k));
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    const std::uint32_t k = queue[qi];
    if (crease[k]) continue;  // a crease voxel joins the cluster next to it, growth stops there
    for (std::uint32_t e = deg[k]; e < deg[k + 1]; ++e) {
      const std::uint32_t j = adj[e];
      if (cluster_of_voxel[j] >= 0 || (n_in[j] > 0 && !crease[j])) continue;
      cluster_of_voxel[j] = cluster_of_voxel[k];
      queue.push_back(j);
    }
  }
  // Per cluster: points inside the box and points outside it (the spill).
  std::vector<double> in(nclusters, 0), spill(nclusters, 0);
  for (std::size_t k = 0; k < nv; ++k) {
    const int c = cluster_of_voxel[k];
    if (c < 0) continue;
    in[c] += n_in[k];
    spill[c] += n_out[k];
  }
  // The cluster that explains the box: the most points inside it, less those outside it.
  int best = 0;
  for (int c = 1; c < nclusters; ++c)
    if (in[c] - prm.spill_weight * spill[c] > in[best] - prm.spill_weight * spill[best]) best = c;
  // Fragments of the target (split by holes, an occluder or a crease) stay inside the box; other
  // objects go on outside it.
  std::vector<char> take(nclusters, 0);
  take[best] = 1;
  for (int c = 0; c < nclusters; ++c)
    if (spill[c] <= prm.fragment_spill_max * in[c] && in[c] >= prm.fragment_min_share * in[best]) take[c] = 1;
  for (std::size_t i = 0; i < n_box; ++i) {
    const int c = cluster_of_voxel[voxel_of_point[i]];
    if (c >= 0 && take[c]) out.keep.push_back(i);
  }
  return out;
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
  if (!(concave_angle_deg >= 0 && concave_angle_deg < 180)) return make_error("must be in [0, 180)", "concave_angle_deg");
  if (!(context_margin >= 0 && context_margin <= 2)) return make_error("must be in [0, 2]", "context_margin");
  if (!(spill_weight >= 0)) return make_error("must be >= 0", "spill_weight");
  if (!(fragment_spill_max >= 0)) return make_error("must be >= 0", "fragment_spill_max");
  if (!(fragment_min_share >= 0 && fragment_min_share <= 1)) return make_error("must be in [0, 1]", "fragment_min_share");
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

// Runs one pipeline and stamps its result with the time it took.
template <class Pipeline>
static OgResult timed(Pipeline pipeline) {
  const auto t0 = Clock::now();
  OgResult r = pipeline();
  r.time_ms = ms_since(t0);
  return r;
}

static OgResult og_pipeline(const OrganizedCloud& cloud, const Box& box, const Plane& table, const OgParams& prm) {
  OgResult r;
  r.table = table;
  PixelRect rect;
  BoxPoints bp;
  if (!valid_points_in_box(cloud, box, r, rect, bp)) return r;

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
  if (above.point.empty()) return fail(r, Failure::kNothingAboveTable, "every valid point is on or below the table");

  std::vector<std::size_t> keep;  // into `above`
  if (!prm.cluster) {
    keep.resize(above.point.size());
    std::iota(keep.begin(), keep.end(), 0);
    r.clusters = 1;
  } else {
    Selection sel = segment_and_select(cloud, rect, above, table, prm);
    r.clusters = sel.clusters;
    if (sel.clusters == 0)
      return fail(r, Failure::kNoCluster, "no cluster of at least " + std::to_string(prm.min_cluster_voxels) + " voxels");
    keep = std::move(sel.keep);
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
  fit_grasp_pose(r, pts, prm);
  return r;
}

OgResult run_og(const OrganizedCloud& cloud, const Box& box, const Plane& table, const OgParams& prm) {
  return timed([&] { return og_pipeline(cloud, box, table, prm); });
}

static OgResult paper_pipeline(const OrganizedCloud& cloud, const Box& box, const PaperParams& prm) {
  OgResult r;
  PixelRect rect;
  BoxPoints bp;
  if (!valid_points_in_box(cloud, box, r, rect, bp)) return r;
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
  if (r.kept.empty()) return fail(r, Failure::kNothingAboveTable, "every valid point is on the box's RANSAC plane");
  r.centroid = r.grasp_point = mean / static_cast<double>(r.kept.size());
  r.clusters = 1;
  return r;
}

OgResult run_paper_rule(const OrganizedCloud& cloud, const Box& box, const PaperParams& prm) {
  return timed([&] { return paper_pipeline(cloud, box, prm); });
}

}  // namespace imdial::grasp
