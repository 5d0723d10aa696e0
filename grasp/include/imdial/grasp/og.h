// The object grasping module (OG): a 2D box in an organized cloud -> a 3D target and a grasp.
//
// Pipeline (run_og), all in the camera frame (metres):
//   1. the table plane, fitted once per frame (fit_table: PCL SACSegmentation, RANSAC with an
//      explicit threshold and iteration cap, SACMODEL_PERPENDICULAR_PLANE around an axis prior);
//   2. the box's pixels -> points; invalid (NaN) points dropped;
//   3. points on or below the table (signed distance <= above_table) removed;
//   4. voxel downsampling (the box plus a context ring around it), Euclidean clustering of the
//      voxels cut at concave creases (touching or stacked objects), and the clusters that best
//      explain the box kept: the one with the most points in the box less twice its spill
//      (points outside the box: an occluder or a neighbour goes on beyond the box, the target
//      does not), plus fragments of the target that stay inside the box;
//   5. centroid = mean of the kept points (the paper's rule; biased towards the camera since only
//      visible faces are seen) and grasp_point = the centre of the kept points' footprint on the
//      table (PCA-aligned bounding rectangle) raised by half the object's height;
//   6. pose: approach along -normal (top-down), the fingers close along the footprint's minor
//      axis (PCA yaw), width = minor extent + finger_margin checked against max_opening.
// run_paper_rule is the paper's rule as written: box points, one RANSAC plane inside the box
// removed, mean of the rest; run_rule runs either (OgRule, imdial replay --og). Parameters and
// their sources: grasp/README.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imdial/formats/box.h"
#include "imdial/grasp/cloud.h"

namespace imdial::grasp {

// n . p + d = 0 with |n| = 1, oriented so that the camera (origin) is on the positive side:
// signed_distance > 0 is "above the table".
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double d = 0;
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
};

struct TableParams {
  double threshold = 0.01;      // RANSAC inlier distance (m); PCL's default of 0 is a trap
  int max_iterations = 1000;    // cap; RANSAC stops earlier by its adaptive count (p = 0.99)
  int stride = 4;               // fit on every stride-th pixel in u and v (19.2k of 307k at VGA)
  double eps_angle_deg = 10;    // PERPENDICULAR_PLANE: normal within this angle of the axis
  // Prior table normal in the camera frame. Unset: an unconstrained plane fit on a coarser grid
  // (stride * 2) gives the axis (in a tabletop frame the table is the largest plane).
  std::optional<Eigen::Vector3d> axis;
  Status check() const;
};

// Fits the table once for a frame. Fails when the cloud has fewer than 3 valid points or
// RANSAC finds no plane.
Result<Plane> fit_table(const OrganizedCloud& cloud, const TableParams& params = {});

struct OgParams {
  TableParams table;
  double above_table = 0.01;    // keep points more than this above the plane (m)
  double voxel = 0.004;         // voxel edge for downsampling before clustering (m)
  double cluster_tolerance = 0.009;  // Euclidean clustering distance between voxel centres (m)
  int min_cluster_voxels = 5;   // smaller clusters are noise
  bool cluster = true;          // false: keep every above-table point (ablation)
  // Concave creases cut the clusters: voxels whose normal and a neighbour's differ by more than
  // this (deg) and turn towards each other (a valley: a box standing on or leaning against
  // another; one convex object has no valleys). 0 = plain Euclidean clustering.
  double concave_angle_deg = 20;
  // Each side of the box is widened by this share of the box's size to see which clusters go on
  // outside the box (their spill): the target ends at the box border, an occluder in front of it
  // or a neighbour reaching into the box does not. 0 = no context (the largest cluster is kept).
  double context_margin = 0.25;
  double spill_weight = 2.0;   // best cluster = argmax (its points in the box - this * its spill)
  // Also kept: fragments of the target (split by holes, an occluder or a crease), clusters whose
  // spill is <= fragment_spill_max of their points in the box and that hold >= fragment_min_share
  // of the best cluster's points.
  double fragment_spill_max = 0.1;
  double fragment_min_share = 0.1;
  double max_opening = 0.10;    // Kinova Gen3 lite 2-finger gripper, fully open (m); README
  double finger_margin = 0.01;  // clearance added to the object width (m)
  double yaw_ratio_min = 1.5;   // lambda1 / lambda2 below this: yaw undefined (round/square)
  double height_quantile = 0.98;  // object height = this quantile of heights above the plane
  double extent_quantile = 0.01;  // footprint extents from these tails (robust to stray points)
  Status check() const;
};

enum class Failure {
  kNone,
  kEmptyBox,          // the box does not overlap the image
  kNoValidPoints,     // every pixel in the box is invalid (no depth)
  kNoTable,           // no table plane could be fitted
  kNothingAboveTable, // every valid point is on or below the table
  kNoCluster,         // no cluster reached min_cluster_voxels
  kTooWide,           // the object is wider than the gripper opens (centroid still valid)
};
std::string_view to_string(Failure failure);

struct GraspPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // grasp point, camera frame
  Eigen::Vector3d approach = Eigen::Vector3d::Zero();  // unit, -table normal
  Eigen::Vector3d closing = Eigen::Vector3d::Zero();   // unit, the fingers close along it
  double yaw = 0;          // rad in (-pi/2, pi/2]: closing direction in the table frame (below)
  bool yaw_defined = false;
  double axis_ratio = 0;   // lambda1 / lambda2 of the footprint
  double width = 0;        // minor extent + finger_margin (m)
  // Gripper frame: x = closing, z = approach, y = z cross x.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// The table frame used for yaw: z = table normal, x = the camera's x axis projected on the
// table, y = z cross x.
Eigen::Matrix3d table_from_camera(const Plane& table);

struct OgResult {
  Failure failure = Failure::kNone;
  std::string detail;  // one line, for failures
  bool localised() const { return failure == Failure::kNone || failure == Failure::kTooWide; }
  bool graspable() const { return failure == Failure::kNone; }

  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();     // mean of the kept points
  Eigen::Vector3d grasp_point = Eigen::Vector3d::Zero();  // bias-corrected target
  GraspPose pose;
  double height = 0;  // object height above the table (m)
  Plane table;

  std::size_t box_pixels = 0;    // pixels of the (clipped) box
  std::size_t valid_points = 0;  // with depth
  std::size_t plane_points = 0;  // on or below the table (removed)
  std::size_t above_table = 0;
  std::size_t clusters = 0;
  std::vector<std::uint32_t> kept;  // pixel indices (v * width + u) of the kept points
  double time_ms = 0;
};

// Step 6 on any kept points (camera frame), in the table frame of result.table: fills
// grasp_point, height and pose; failure = too_wide (with its detail) when the width exceeds
// max_opening. Nothing happens for no points.
void fit_grasp_pose(OgResult& result, const std::vector<Eigen::Vector3d>& kept_points, const OgParams& params);

// With the frame's table already fitted (replay fits once per frame).
OgResult run_og(const OrganizedCloud& cloud, const Box& box_in_image, const Plane& table, const OgParams& params = {});
// Fits the table first (time_ms includes the fit).
OgResult run_og(const OrganizedCloud& cloud, const Box& box_in_image, const OgParams& params = {});

struct PaperParams {
  double threshold = 0.01;   // RANSAC distance (m)
  int max_iterations = 1000;
};
// The paper's rule: points in the box, the RANSAC plane of those points removed, mean of the
// rest. Fills failure, centroid (= grasp_point), counts, kept, time_ms; no pose.
OgResult run_paper_rule(const OrganizedCloud& cloud, const Box& box_in_image, const PaperParams& params = {});

// Which rule turns the box into the 3D target (imdial replay --og): the full pipeline, imdial's
// default (run_og), or the paper's rule as written (run_paper_rule).
enum class OgRule { kFull, kPaper };
// "full" or "paper"; anything else is an error that names both.
Result<OgRule> parse_og_rule(std::string_view text);
std::string_view to_string(OgRule rule);

// One rule on one box, the frame's table already fitted. kFull is run_og. kPaper is
// run_paper_rule's target and counts (its failures: empty_box, no_valid_points,
// nothing_above_table) with a grasp pose made as run_og's step 6 (fit_grasp_pose) from the
// paper rule's kept points in the frame's table, except that the position stays the paper's
// target: centroid = grasp_point = pose.position, the mean. Its too_wide check applies;
// `table` is the frame's (the box's own RANSAC plane is not kept).
OgResult run_rule(OgRule rule, const OrganizedCloud& cloud, const Box& box_in_image, const Plane& table,
                  const OgParams& og, const PaperParams& paper);
// Fits the frame's table first (time_ms includes the fit); no table: failure no_table.
OgResult run_rule(OgRule rule, const OrganizedCloud& cloud, const Box& box_in_image, const OgParams& og,
                  const PaperParams& paper);

// The pixel range [u0, u1) x [v0, v1) a box covers: pixel (u, v) is inside when its centre
// (u + 0.5, v + 0.5) is inside the box clipped to the image.
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  bool empty() const { return u1 <= u0 || v1 <= v0; }
  std::size_t area() const { return empty() ? 0 : static_cast<std::size_t>(u1 - u0) * (v1 - v0); }
};
PixelRect pixel_rect(const Box& box, int width, int height);

}  // namespace imdial::grasp
