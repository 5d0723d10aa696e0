// The choice between OG's two rules (imdial replay --og): the full pipeline or the paper's rule,
// the latter given a grasp pose so that both reach the same output.
#include <chrono>

#include "imdial/grasp/og.h"

namespace imdial::grasp {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// The paper's target, and a pose from its kept points in the frame's table.
OgResult paper_with_pose(const OrganizedCloud& cloud, const Box& box, const Plane& table, const OgParams& og,
                         const PaperParams& paper) {
  OgResult r = run_paper_rule(cloud, box, paper);
  r.table = table;
  if (!r.localised()) return r;
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(r.kept.size());
  for (auto i : r.kept) pts.push_back(cloud.points[i].cast<double>());
  fit_grasp_pose(r, pts, og);
  r.grasp_point = r.pose.position = r.centroid;  // the paper grasps at the mean
  return r;
}

}  // namespace

Result<OgRule> parse_og_rule(std::string_view text) {
  if (text == "full") return OgRule::kFull;
  if (text == "paper") return OgRule::kPaper;
  return make_error("unknown rule '" + std::string(text) + "' (expected full or paper)");
}

std::string_view to_string(OgRule rule) { return rule == OgRule::kPaper ? "paper" : "full"; }

OgResult run_rule(OgRule rule, const OrganizedCloud& cloud, const Box& box, const Plane& table, const OgParams& og,
                  const PaperParams& paper) {
  if (rule == OgRule::kFull) return run_og(cloud, box, table, og);
  const auto t0 = Clock::now();
  OgResult r = paper_with_pose(cloud, box, table, og, paper);
  r.time_ms = ms_since(t0);
  return r;
}

OgResult run_rule(OgRule rule, const OrganizedCloud& cloud, const Box& box, const OgParams& og, const PaperParams& paper) {
  if (rule == OgRule::kFull) return run_og(cloud, box, og);
  const auto t0 = Clock::now();
  OgResult r;
  if (auto table = fit_table(cloud, og.table)) {
    r = paper_with_pose(cloud, box, *table, og, paper);
  } else {
    r.failure = Failure::kNoTable;
    r.detail = table.error().message;
    r.box_pixels = pixel_rect(box, cloud.width, cloud.height).area();
  }
  r.time_ms = ms_since(t0);
  return r;
}

}  // namespace imdial::grasp
