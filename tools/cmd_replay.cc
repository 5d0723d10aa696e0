// imdial replay / replay-bench: the object grasping module on recorded clouds.
#include <array>
#include <cstdio>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/json.h"
#include "imdial/formats/text.h"
#include "imdial/grasp/cloud.h"
#include "imdial/grasp/replay.h"

namespace imdial::tools {
namespace {

void add_og_options(CLI::App& app, grasp::OgParams& p, bool& no_cluster) {
  add_option_with_default(app, "--plane-threshold", p.table.threshold, "table RANSAC inlier distance, m (default {})");
  add_option_with_default(app, "--above-table", p.above_table, "keep points this far above the table, m (default {})");
  add_option_with_default(app, "--voxel", p.voxel, "voxel edge before clustering, m (default {})");
  add_option_with_default(app, "--cluster-tolerance", p.cluster_tolerance, "Euclidean clustering distance, m (default {})");
  add_option_with_default(app, "--concave-angle", p.concave_angle_deg,
                          "cut clusters at concave creases sharper than this, degrees; 0 = off (default {})");
  add_option_with_default(app, "--context-margin", p.context_margin,
                          "widen each side of the box by this share of its size to see clusters spill; 0 = off (default {})");
  add_option_with_default(app, "--spill-weight", p.spill_weight,
                          "best cluster = argmax(points in the box - this x points spilling out) (default {})");
  add_option_with_default(app, "--fragment-spill-max", p.fragment_spill_max,
                          "keep other clusters spilling at most this share of their points as the target's fragments (default {})");
  add_option_with_default(app, "--max-opening", p.max_opening, "gripper maximum opening, m (default {:.2f}, Kinova Gen3 lite)");
  app.add_flag("--no-cluster", no_cluster, "keep every above-table point (ablation)");
}

// Exit 1 when some episodes or clouds could not be used (each reported), else 0.
int findings_exit(const std::vector<Error>& errors) {
  if (errors.empty()) return 0;
  report_errors(errors);
  return exit_code(ExitCode::kFindings);
}

}  // namespace

int run_replay(int argc, char** argv) {
  grasp::ReplayOptions o;
  std::string box, intrinsics;
  CommandApp app("replay",
                 "Replay the object grasping module: EPISODES (trace or prediction lines: id, box) with "
                 "--dataset (the records' clouds) -> GRASPS.jsonl; or one --cloud X.pcd --box x1,y1,x2,y2.");
  app.add_option("episodes", o.episodes, "trace / prediction JSON Lines (id, box)");
  app.add_option("--dataset", o.dataset, "IM-Dial file with the records (their cloud field)");
  add_media_root_options(app, o.roots, true);
  app.add_option("--cloud", o.cloud, "one cloud: .pcd, or a 16-bit depth .png");
  app.add_option("--box", box, "the box x1,y1,x2,y2 (pixels) for --cloud");
  const Intrinsics& d435 = grasp::kD435Intrinsics;  // what run_replay reads a depth PNG with by default
  app.add_option("--intrinsics", intrinsics,
                 with_default("fx,fy,cx,cy for a depth PNG (default D435 {})", std::array{d435.fx, d435.fy, d435.cx, d435.cy}));
  add_option_with_default(app, "--depth-scale", o.depth_scale, "metres per depth unit for a depth PNG (default {})");
  app.add_option("-o,--output", o.output, "GRASPS.jsonl (default: stdout)");
  app.add_option("--viz", o.viz_dir, "write <id>.png (box + kept points) and <id>-top.png (top-down view) here");
  app.add_flag("--fill-depth", o.fill_depth, "fill depth holes in the box first (NYU colourisation, CHOLMOD)");
  std::string rule;
  app.add_option("--og", rule,
                 with_default("the 3D target: full (the OG pipeline) or paper (box points, RANSAC plane, mean; pose from "
                              "its points); default {}",
                              grasp::to_string(o.rule)));
  bool no_cluster = false;
  add_og_options(app, o.og, no_cluster);
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (app.format() == OutputFormat::kJson && o.output.empty())
    return report_error(make_error("the JSON summary needs -o GRASPS.jsonl (stdout holds the grasp lines)", "--format"));
  o.og.cluster = !no_cluster;
  if (int rc = parse_if_given(app, "--og", rule, grasp::parse_og_rule, o.rule); rc >= 0) return rc;
  if (!box.empty()) {
    auto b = box_from_text(box);
    if (!b) return report_error(make_error(b.error().message, "--box"));
    o.box = *b;
  }
  if (!intrinsics.empty()) {
    const auto k = split_four_numbers(intrinsics);
    if (!k) return report_error(make_error("'" + intrinsics + "' is not fx,fy,cx,cy", "--intrinsics"));
    o.intrinsics = Intrinsics{k->values[0], k->values[1], k->values[2], k->values[3]};
  }
  auto r = grasp::run_replay(o);
  if (!r) return report_error(r.error());
  if (o.output.empty()) {
    for (const auto& l : r->lines) std::cout << l << '\n';
  } else if (app.format() == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("og").value(grasp::to_string(o.rule)).key("episodes").value(static_cast<std::int64_t>(r->episodes));
    w.key("graspable").value(static_cast<std::int64_t>(r->graspable)).key("failed").value(static_cast<std::int64_t>(r->failed));
    w.key("errors").value(static_cast<std::int64_t>(r->errors.size())).key("output").value(o.output.string());
    w.key("median_og_ms");
    if (r->times_ms.empty()) w.null();
    else w.value(grasp::median(r->times_ms));
    w.end_object();
    std::cout << w.str() << '\n';
  } else {
    // Times are here, not in the output, so GRASPS.jsonl is the same byte for byte on every run.
    std::string times;
    if (!r->times_ms.empty()) {
      char b[64];
      std::snprintf(b, sizeof b, "; OG time per box: median %.1f ms", grasp::median(r->times_ms));
      times = b;
    }
    std::cerr << "imdial replay: og " << grasp::to_string(o.rule) << ", " << plural(r->episodes, "episode") << ", "
              << r->graspable << " graspable, " << r->failed << " with a failure reason -> " << o.output.string() << times
              << '\n';
  }
  return findings_exit(r->errors);
}

int run_replay_bench(int argc, char** argv) {
  grasp::BenchOptions o;
  CommandApp app("replay-bench",
                 "Compare the paper's rule (box + RANSAC + mean) with the full OG pipeline on a folder of "
                 "labelled clouds (mOSD labels: 1-9 table, 20+ objects by tens): centroid error, kept-point "
                 "precision and recall, success (error < --success-mm).");
  app.add_option("dir", o.dir, "folder of labelled .pcd files")->required();
  add_option_with_default(app, "--success-mm", o.success_mm, "success threshold on the centroid error (default {})");
  add_option_with_default(app, "--min-points", o.min_points, "ignore label groups with fewer valid points (default {})");
  app.add_option("--scenes", o.scenes,
                 "only these .pcd files of the folder, comma-separated (e.g. a held-out set: grasp/README.md)")
      ->delimiter(',');
  bool no_cluster = false;
  add_og_options(app, o.og, no_cluster);
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  o.og.cluster = !no_cluster;
  auto r = grasp::run_replay_bench(o);
  if (!r) return report_error(r.error());
  if (app.format() == OutputFormat::kJson)
    std::cout << grasp::format_bench_json(*r) << '\n';
  else
    std::cout << grasp::format_bench_table(*r, o.success_mm);
  return findings_exit(r->errors);
}

}  // namespace imdial::tools
