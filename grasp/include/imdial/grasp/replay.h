// Offline replay of OG: episodes (a trace / prediction line's chosen box + its record's cloud),
// one cloud and box, and the benchmark over labelled clouds (ground truth from per-point labels).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/grasp/cloud.h"
#include "imdial/grasp/og.h"

namespace imdial::grasp {

// ---- Ground truth from labels (mOSD convention: 0 invalid, 1-9 table, 20+ objects by tens) ---
struct LabelledObject {
  std::uint32_t object = 0;  // label / 10 (2, 3, ...)
  Box box;                   // pixel bounding box of its valid labelled points
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // mean of those points
  std::vector<std::uint32_t> pixels;                   // their indices
};
// Objects with at least `min_points` valid points, by object id.
std::vector<LabelledObject> labelled_objects(const OrganizedCloud& cloud, std::size_t min_points = 200);

// Scores of a kept-point set against an object.
struct Accuracy {
  double centroid_error_mm = 0;
  double precision = 0;  // kept points that are the object's
  double recall = 0;     // the object's points that were kept
  bool success = false;  // centroid error < success_mm
};
Accuracy score(const OgResult& result, const LabelledObject& truth, double success_mm = 20);

// ---- imdial replay --------------------------------------------------------------------------
struct ReplayOptions {
  std::filesystem::path episodes;  // trace / prediction JSON Lines (id, box)
  std::filesystem::path dataset;   // IM-Dial file holding the records (their `cloud`)
  MediaRoots roots;                // --image-root, --cloud-root: where their files resolve
  std::filesystem::path cloud;     // or: one cloud (.pcd, or a depth PNG with --intrinsics)
  std::optional<Box> box;          //     and one box
  std::optional<Intrinsics> intrinsics;  // for a depth PNG given with --cloud
  double depth_scale = kD435DepthScale;
  std::filesystem::path output;    // GRASPS.jsonl; empty = stdout
  std::filesystem::path viz_dir;   // per episode: <id>.png (box + kept points) and <id>-top.png
  bool fill_depth = false;         // fill depth holes in the box before OG (fill.h)
  OgRule rule = OgRule::kFull;     // --og: the full pipeline, or the paper's rule (run_rule)
  OgParams og;                     // the full pipeline's, the frame's table and the pose's
  PaperParams paper;               // the paper rule's box RANSAC
  Status check() const;
};

struct ReplaySummary {
  std::size_t episodes = 0;
  std::size_t graspable = 0;
  std::size_t failed = 0;            // OG ran and reported a failure reason
  std::vector<Error> errors;         // episodes that could not be replayed (bad line, no cloud, ...)
  std::vector<std::string> lines;    // the GRASPS.jsonl lines written
  std::vector<double> times_ms;      // per episode the OG ran on (not in the lines: they reproduce byte for byte)
};
// Reads, replays and writes every episode; bad episodes are reported, not dropped silently.
Result<ReplaySummary> run_replay(const ReplayOptions& options);

// The JSON line of one result (id, box, the rule that ran, failure, centroid, grasp point, pose,
// counts, time).
std::string format_grasp_line(const std::string& id, const Box& box, OgRule rule, const OgResult& result);

// Writes DIR/<stem>.png (colour, box, kept points) and DIR/<stem>-top.png (top-down view).
Status write_viz(const OrganizedCloud& cloud, const Box& box, const OgResult& result,
                 const std::filesystem::path& dir, const std::string& stem);

// ---- imdial replay-bench --------------------------------------------------------------------
struct BenchOptions {
  std::filesystem::path dir;     // labelled .pcd files
  // File names in `dir` to run on, in this order (a tuning or held-out set); empty: every .pcd.
  std::vector<std::string> scenes;
  OgParams og;
  PaperParams paper;
  double success_mm = 20;
  std::size_t min_points = 200;  // ignore label groups smaller than this
  Status check() const;
};

struct BenchRow {
  std::string file;
  std::uint32_t object = 0;
  std::size_t points = 0;
  Accuracy paper, ours;
  Failure paper_failure = Failure::kNone, ours_failure = Failure::kNone;
  double paper_ms = 0, ours_ms = 0;
};

struct BenchReport {
  std::vector<BenchRow> rows;
  std::vector<Error> errors;  // unreadable or unlabelled files
  double table_ms = 0;        // mean per-frame table fit
};
Result<BenchReport> run_replay_bench(const BenchOptions& options);
// Markdown: one row per file (objects, mean error, success, precision, recall per method), a
// total row, and the per-box time of each method (median and p90; the frame's table fit apart).
std::string format_bench_table(const BenchReport& report, double success_mm = 20);
// The median of `values`: the middle one for an odd count, the mean of the two middle ones for an
// even count; NaN for none (the table prints "-").
double median(std::vector<double> values);
// The q-quantile (0 <= q <= 1) by the nearest rank: the smallest value with at least q of them at
// or below it; NaN for none.
double quantile(std::vector<double> values, double q);
std::string format_bench_json(const BenchReport& report);

}  // namespace imdial::grasp
