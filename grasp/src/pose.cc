// Step 6 of OG, shared by both rules: from the kept points to the grasp point and the gripper's
// pose in the table frame (footprint PCA, height quantile), and the gripper-opening check.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>

#include "imdial/grasp/og.h"

namespace imdial::grasp {
namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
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

void fit_grasp_pose(OgResult& r, const std::vector<Eigen::Vector3d>& kept_points, const OgParams& prm) {
  if (kept_points.empty()) return;
  grasp_from_points(r, kept_points, prm);
  if (r.pose.width > prm.max_opening) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "object is %.0f mm wide across the gripper (+%.0f mm margin), the gripper opens %.0f mm",
                  (r.pose.width - prm.finger_margin) * 1000, prm.finger_margin * 1000, prm.max_opening * 1000);
    r.failure = Failure::kTooWide;
    r.detail = buf;
  }
}

}  // namespace imdial::grasp
