// imdial replay and replay-bench: episodes -> OG -> GRASPS.jsonl, and the labelled benchmark.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include <opencv2/imgproc.hpp>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/drawing.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/imdial_reader.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/formats/text.h"
#include "imdial/grasp/fill.h"
#include "imdial/grasp/replay.h"

namespace imdial::grasp {
namespace {

void vec(JsonWriter& w, const Eigen::Vector3d& v) {
  w.begin_array();
  for (int k = 0; k < 3; ++k) w.value(round_decimals(v[k], 6));
  w.end_array();
}

double r3(double v) { return round_decimals(v, 3); }
double r6(double v) { return round_decimals(v, 6); }

}  // namespace

std::vector<LabelledObject> labelled_objects(const OrganizedCloud& c, std::size_t min_points) {
  std::map<std::uint32_t, LabelledObject> by;
  std::map<std::uint32_t, std::array<int, 4>> bb;
  if (!c.has_labels()) return {};
  const int w = c.organized() ? c.width : static_cast<int>(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::uint32_t l = c.labels[i];
    if (l < 20 || !c.valid(i)) continue;
    auto& o = by[l / 10];
    o.object = l / 10;
    o.pixels.push_back(static_cast<std::uint32_t>(i));
    o.centroid += c.points[i].cast<double>();
    const int u = static_cast<int>(i % w), v = static_cast<int>(i / w);
    auto [it, fresh] = bb.try_emplace(l / 10, std::array<int, 4>{u, v, u, v});
    auto& b = it->second;
    b = {std::min(b[0], u), std::min(b[1], v), std::max(b[2], u), std::max(b[3], v)};
  }
  std::vector<LabelledObject> out;
  for (auto& [id, o] : by) {
    if (o.pixels.size() < min_points) continue;
    o.centroid /= static_cast<double>(o.pixels.size());
    const auto& b = bb[id];
    o.box = Box{double(b[0]), double(b[1]), double(b[2] + 1), double(b[3] + 1)};
    out.push_back(std::move(o));
  }
  return out;
}

Accuracy score(const OgResult& r, const LabelledObject& t, double success_mm) {
  Accuracy a;
  if (!r.localised()) {
    a.centroid_error_mm = std::numeric_limits<double>::infinity();
    return a;
  }
  a.centroid_error_mm = (r.centroid - t.centroid).norm() * 1000;
  std::unordered_set<std::uint32_t> mine(t.pixels.begin(), t.pixels.end());
  std::size_t hit = 0;
  for (auto i : r.kept) hit += mine.count(i);
  a.precision = r.kept.empty() ? 0 : double(hit) / r.kept.size();
  a.recall = t.pixels.empty() ? 0 : double(hit) / t.pixels.size();
  a.success = a.centroid_error_mm < success_mm;
  return a;
}

std::string format_grasp_line(const std::string& id, const Box& box, OgRule rule, const OgResult& r) {
  JsonWriter w;
  w.begin_object().key("id").value(id);
  w.key("box").value(box);
  w.key("og").value(to_string(rule));
  w.key("failure").value(to_string(r.failure));
  if (!r.detail.empty()) w.key("detail").value(r.detail);
  if (r.localised()) {
    vec(w.key("centroid"), r.centroid);
    vec(w.key("grasp_point"), r.grasp_point);
    w.key("height").value(r6(r.height));
    const GraspPose& g = r.pose;
    w.key("pose").begin_object();
    vec(w.key("position"), g.position);
    vec(w.key("approach"), g.approach);
    vec(w.key("closing"), g.closing);
    w.key("yaw").value(r3(g.yaw)).key("yaw_defined").value(g.yaw_defined).key("axis_ratio").value(r3(g.axis_ratio));
    w.key("width").value(r6(g.width));
    const auto& q = g.orientation;
    w.key("quaternion_wxyz").begin_array().value(r6(q.w())).value(r6(q.x())).value(r6(q.y())).value(r6(q.z())).end_array();
    w.end_object();
  } else {
    w.key("centroid").null().key("grasp_point").null().key("pose").null();
  }
  w.key("points").begin_object().key("box").value(static_cast<std::int64_t>(r.box_pixels));
  w.key("valid").value(static_cast<std::int64_t>(r.valid_points)).key("plane_inliers").value(static_cast<std::int64_t>(r.plane_points));
  w.key("above_table").value(static_cast<std::int64_t>(r.above_table)).key("kept").value(static_cast<std::int64_t>(r.kept.size()));
  w.end_object();
  w.key("clusters").value(static_cast<std::int64_t>(r.clusters));
  if (r.table.normal.norm() > 0) {
    w.key("table").begin_array();
    for (int k = 0; k < 3; ++k) w.value(r6(r.table.normal[k]));
    w.value(r6(r.table.d)).end_array();
  }
  // No time: the output is the same byte for byte on every run (the summary has the times).
  w.end_object();
  return w.take();
}

Status write_viz(const OrganizedCloud& c, const Box& box, const OgResult& r, const std::filesystem::path& dir,
                 const std::string& stem) {
  if (!c.organized()) return make_error("--viz needs an organized cloud", "viz");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error("cannot create folder: " + ec.message(), dir.string());
  cv::Mat img(c.height, c.width, CV_8UC3);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
      cv::Vec3b px(0, 0, 0);
      if (c.has_colors()) {
        px = {c.colors[i][2], c.colors[i][1], c.colors[i][0]};
      } else if (c.valid(i)) {
        const auto g = static_cast<uchar>(std::clamp(255 - c.points[i].z() * 150, 20.0f, 255.0f));
        px = {g, g, g};
      }
      img.at<cv::Vec3b>(v, u) = px;
    }
  for (auto i : r.kept) {
    auto& px = img.at<cv::Vec3b>(static_cast<int>(i / c.width), static_cast<int>(i % c.width));
    px = {static_cast<uchar>(px[0] / 3), static_cast<uchar>(px[1] / 3), static_cast<uchar>(128 + px[2] / 2)};
  }
  // Truncated corners, not smoothed: the pictures replay --viz has always made.
  draw_box(img, box, {{0, 255, 0}, 2, false, BoxPixels::kTruncatedInclusive});
  if (r.localised()) {
    if (auto k = estimate_intrinsics(c)) {
      const auto pc = project(r.centroid, *k), pg = project(r.grasp_point, *k);
      cv::drawMarker(img, cv::Point(int(pc.x()), int(pc.y())), {255, 255, 0}, cv::MARKER_CROSS, 14, 2);
      cv::drawMarker(img, cv::Point(int(pg.x()), int(pg.y())), {0, 255, 255}, cv::MARKER_TILTED_CROSS, 14, 2);
    }
  }
  // Top-down: the box's valid points in the table frame, 2 px per mm around the kept points.
  const int S = 400;
  cv::Mat top(S, S, CV_8UC3, cv::Scalar(255, 255, 255));
  if (r.table.normal.norm() > 0 && r.localised()) {
    const Eigen::Matrix3d R = table_from_camera(r.table);
    const Eigen::Vector2d o = (R * r.grasp_point).head<2>();
    auto to_px = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector2d q = (R * p).head<2>() - o;
      return cv::Point(int(S / 2 + q.x() * 2000), int(S / 2 - q.y() * 2000));
    };
    const PixelRect rect = pixel_rect(box, c.width, c.height);
    for (int v = rect.v0; v < rect.v1; ++v)
      for (int u = rect.u0; u < rect.u1; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
        if (!c.valid(i)) continue;
        const cv::Point p = to_px(c.points[i].cast<double>());
        if (p.x >= 0 && p.y >= 0 && p.x < S && p.y < S) top.at<cv::Vec3b>(p) = {170, 170, 170};
      }
    for (auto i : r.kept) {
      const cv::Point p = to_px(c.points[i].cast<double>());
      if (p.x >= 0 && p.y >= 0 && p.x < S && p.y < S) top.at<cv::Vec3b>(p) = {30, 30, 200};
    }
    const Eigen::Vector3d half = r.pose.closing * r.pose.width / 2;
    cv::line(top, to_px(r.grasp_point - half), to_px(r.grasp_point + half), {0, 140, 0}, 2);
    cv::drawMarker(top, to_px(r.centroid), {200, 120, 0}, cv::MARKER_CROSS, 12, 2);
    cv::drawMarker(top, to_px(r.grasp_point), {0, 140, 0}, cv::MARKER_TILTED_CROSS, 12, 2);
  }
  draw_text(top, std::string(to_string(r.failure)), 8, 20, 0.5, {0, 0, 0}, /*antialiased=*/false);
  if (auto s = write_png(img, dir / (stem + ".png")); !s) return s;
  return write_png(top, dir / (stem + "-top.png"));
}

Status ReplayOptions::check() const {
  const bool single = !cloud.empty();
  if (single && !episodes.empty()) return make_error("give EPISODES or --cloud, not both", "--cloud");
  if (!single && episodes.empty()) return make_error("give EPISODES (with --dataset) or --cloud X.pcd --box x1,y1,x2,y2", "episodes");
  if (single && !box) return make_error("--cloud needs --box x1,y1,x2,y2", "--box");
  if (!single && box) return make_error("--box goes with --cloud", "--box");
  // Only the order can be checked here (the image size comes with the cloud); a box partly
  // outside the image is clipped by the OG, which reports a box wholly outside as empty_box.
  if (box)
    if (auto fault = box_fault(*box, Size{std::numeric_limits<int>::max(), std::numeric_limits<int>::max()});
        fault && fault->inverted)
      return make_error(to_string(*box) + ": " + fault->message, "--box");
  if (!single && dataset.empty()) return make_error("EPISODES need --dataset (the IM-Dial file with the records' clouds)", "--dataset");
  if (single && !(roots.images.empty() && roots.clouds.empty()))
    return make_error("a root is for the dataset's relative paths; --cloud is a path of its own",
                      roots.images.empty() ? "--cloud-root" : "--image-root");
  if (!(depth_scale > 0)) return make_error("must be > 0", "--depth-scale");
  return og.check();
}

namespace {

struct Episode {
  std::string id;
  std::optional<Box> box;
  std::int64_t line = 0;
};

Result<std::vector<Episode>> read_episodes(const std::filesystem::path& path, std::vector<Error>& errors) {
  auto text = read_input(path, "an episode file (JSON Lines)");
  if (!text) return text.error();
  std::vector<Episode> out;
  std::string_view all = *text;
  std::int64_t line_no = 0;
  std::size_t pos = 0;
  simdjson::dom::parser parser;
  while (pos < all.size()) {
    std::size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    std::string_view line = all.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    simdjson::dom::element root;
    if (auto err = parser.parse(line.data(), line.size()).get(root)) {
      errors.push_back(at_line(make_error(describe_json_error(err), ""), path.string(), line_no));
      continue;
    }
    FieldReader r;
    JsonObject o = r.object(root, "");
    Episode e;
    e.line = line_no;
    e.id = o.string("id");
    if (auto b = o.get("box")) e.box = r.nullable_box(*b, "box");
    else if (!r.failed()) r.fail("box", "missing (the chosen box; null for none)");
    if (r.failed()) {
      errors.push_back(at_line(r.error(), path.string(), line_no));
      continue;
    }
    out.push_back(std::move(e));
  }
  if (out.empty() && errors.empty()) {
    return file_error(path.string(), "no records");
  }
  return out;
}

// The line of an episode whose record's cloud could not be read: written like every other
// episode, so GRASPS.jsonl has one line per episode (eval --grasps counts it as a failure).
std::string cloud_missing_line(const std::string& id, const Box& box, OgRule rule, const std::string& detail) {
  JsonWriter w;
  w.begin_object().key("id").value(id).key("box").begin_array();
  for (double v : box.corners()) w.value(v);
  w.end_array().key("og").value(to_string(rule)).key("failure").value("cloud_missing").key("detail").value(detail);
  w.end_object();
  return w.take();
}

}  // namespace

Result<ReplaySummary> run_replay(const ReplayOptions& opt) {
  if (auto s = opt.check(); !s) return s.error();
  ReplaySummary sum;
  auto replay_one = [&](const OrganizedCloud& cloud, const Plane* table, const std::string& id, const Box& box) -> Status {
    OrganizedCloud filled;
    const OrganizedCloud* use = &cloud;
    if (opt.fill_depth) {
      auto f = fill_depth_in_box(cloud, box, FillOptions{});
      if (!f) return f.error();
      filled = std::move(*f);
      use = &filled;
    }
    OgResult r = table ? run_rule(opt.rule, *use, box, *table, opt.og, opt.paper) : run_rule(opt.rule, *use, box, opt.og, opt.paper);
    if (!table && !r.localised() && r.failure == Failure::kNoTable) r.detail = "no table plane in the frame";
    ++sum.episodes;
    sum.times_ms.push_back(r.time_ms);
    (r.graspable() ? sum.graspable : sum.failed)++;
    sum.lines.push_back(format_grasp_line(id, box, opt.rule, r));
    if (!opt.viz_dir.empty()) {
      std::string stem;
      for (char ch : id) stem += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.') ? ch : '_';
      if (auto s = write_viz(*use, box, r, opt.viz_dir, stem.empty() ? "episode" : stem); !s) return s;
    }
    return Status{};
  };

  if (!opt.cloud.empty()) {
    const auto ext = opt.cloud.extension().string();
    Result<OrganizedCloud> cloud = ext == ".png"
        ? read_depth_png(opt.cloud, opt.intrinsics.value_or(kD435Intrinsics), opt.depth_scale)
        : read_pcd(opt.cloud);
    if (!cloud) return cloud.error();
    if (auto s = replay_one(*cloud, nullptr, opt.cloud.stem().string(), *opt.box); !s) return s.error();
  } else {
    // A dataset that cannot be read at all (no such file, a folder, no records) fails the command;
    // its bad lines are findings, and the episodes of the good records are still replayed.
    ImdialReader reader;
    std::vector<Record> records;
    if (auto s = reader.read(opt.dataset, [&](Record&& r, std::int64_t) { records.push_back(std::move(r)); }); !s)
      return s.error();
    for (const auto& e : reader.errors()) sum.errors.push_back(e);
    std::unordered_map<std::string, const Record*> by_id;
    for (const auto& rec : records) by_id.emplace(rec.id, &rec);
    auto eps = read_episodes(opt.episodes, sum.errors);
    if (!eps) return eps.error();
    // Group by cloud file so each frame is loaded and its table fitted once.
    std::map<std::string, std::pair<OrganizedCloud, std::optional<Plane>>> cache;
    for (const Episode& e : *eps) {
      auto it = by_id.find(e.id);
      auto ep_error = [&](std::string field, std::string msg) {
        sum.errors.push_back(at_line(make_error(std::move(msg), std::move(field)), opt.episodes.string(), e.line));
      };
      if (it == by_id.end()) {
        ep_error("id", "'" + e.id + "' is not a record of " + opt.dataset.string());
        continue;
      }
      const Record& rec = *it->second;
      auto cloud_missing = [&](const std::string& detail) {
        ep_error("id", "record '" + e.id + "': " + detail);
        if (e.box) {
          sum.lines.push_back(cloud_missing_line(e.id, *e.box, opt.rule, detail));
          ++sum.episodes;
          ++sum.failed;
        }
      };
      if (!rec.cloud && e.box) {
        cloud_missing("the record has no cloud");
        continue;
      }
      if (!e.box) {  // the dialogue chose nothing: nothing to grasp, but say so
        JsonWriter w;
        w.begin_object().key("id").value(e.id).key("box").null().key("og").value(to_string(opt.rule));
        w.key("failure").value("no_box").end_object();
        sum.lines.push_back(w.take());
        ++sum.episodes;
        ++sum.failed;
        continue;
      }
      // Not found: the same line every command gives for a missing file (formats/media_paths.h).
      if (auto found = check_cloud_file(opt.dataset, rec, opt.roots); !found) {
        const std::string prefix = "record '" + e.id + "': ";
        const std::string& m = found.error().message;
        cloud_missing(m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m);
        continue;
      }
      const auto key = cloud_path(opt.dataset, rec.cloud->file, opt.roots).string();
      auto c = cache.find(key);
      if (c == cache.end()) {
        const auto color = image_path(opt.dataset, rec.image.file, opt.roots);
        std::error_code ec;
        auto cloud = load_cloud(*rec.cloud, opt.dataset,
                                rec.cloud->format == CloudFormat::kDepth16Png && std::filesystem::is_regular_file(color, ec) ? color
                                                                                                                            : std::filesystem::path{},
                                opt.roots);
        if (!cloud) {
          cloud_missing("cloud: " + cloud.error().str());
          continue;
        }
        auto table = fit_table(*cloud, opt.og.table);
        c = cache.emplace(key, std::pair{std::move(*cloud), table ? std::optional<Plane>(*table) : std::nullopt}).first;
      }
      const auto& [cloud, table] = c->second;
      if (!table) {
        OgResult r;
        r.failure = Failure::kNoTable;
        r.detail = "no table plane in the frame";
        ++sum.episodes;
        ++sum.failed;
        sum.lines.push_back(format_grasp_line(e.id, *e.box, opt.rule, r));
        continue;
      }
      if (auto s = replay_one(cloud, &*table, e.id, *e.box); !s) return s.error();
    }
  }
  std::string out;
  for (const auto& l : sum.lines) out += l + "\n";
  if (!opt.output.empty()) {
    if (auto s = write_file_atomically(opt.output, out); !s) return s.error();
  }
  return sum;
}

Status BenchOptions::check() const {
  if (dir.empty()) return make_error("needs a folder of labelled .pcd files", "dir");
  if (!(success_mm > 0)) return make_error("must be > 0", "--success-mm");
  return og.check();
}

Result<BenchReport> run_replay_bench(const BenchOptions& opt) {
  if (auto s = opt.check(); !s) return s.error();
  std::error_code ec;
  if (!std::filesystem::is_directory(opt.dir, ec)) {
    Error e = make_error("not a folder", "dir");
    e.file = opt.dir.string();
    return e;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& de : std::filesystem::directory_iterator(opt.dir, ec))
    if (de.path().extension() == ".pcd") files.push_back(de.path());
  // natural order: learn3 before learn12
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return natural_less(a.filename().string(), b.filename().string()); });
  if (!opt.scenes.empty()) {  // a named set: each name once, each a .pcd of the folder
    std::vector<std::filesystem::path> chosen;
    for (const std::string& name : opt.scenes) {
      const auto found = std::find_if(files.begin(), files.end(), [&](const auto& f) { return f.filename() == name; });
      if (found == files.end()) {
        Error e = make_error("'" + name + "' is not a .pcd file of this folder", "--scenes");
        e.file = opt.dir.string();
        return e;
      }
      if (std::find(chosen.begin(), chosen.end(), *found) != chosen.end())
        return make_error("'" + name + "' is named twice", "--scenes");
      chosen.push_back(*found);
    }
    files = std::move(chosen);
  }
  BenchReport rep;
  if (files.empty()) {
    Error e = make_error("no .pcd files", "dir");
    e.file = opt.dir.string();
    return e;
  }
  double table_ms = 0;
  std::size_t frames = 0;
  for (const auto& f : files) {
    auto cloud = read_pcd(f);
    if (!cloud) {
      rep.errors.push_back(cloud.error());
      continue;
    }
    if (!cloud->has_labels()) {
      Error e = make_error("no label field (replay-bench needs labelled clouds)", "FIELDS");
      e.file = f.string();
      rep.errors.push_back(e);
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto table = fit_table(*cloud, opt.og.table);
    table_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++frames;
    for (const auto& obj : labelled_objects(*cloud, opt.min_points)) {
      BenchRow row;
      row.file = f.filename().string();
      row.object = obj.object;
      row.points = obj.pixels.size();
      OgResult paper = run_paper_rule(*cloud, obj.box, opt.paper);
      OgResult ours;
      if (table) {
        ours = run_og(*cloud, obj.box, *table, opt.og);
      } else {
        ours.failure = Failure::kNoTable;
      }
      row.paper = score(paper, obj, opt.success_mm);
      row.ours = score(ours, obj, opt.success_mm);
      row.paper_failure = paper.failure;
      row.ours_failure = ours.failure;
      row.paper_ms = paper.time_ms;
      row.ours_ms = ours.time_ms;
      rep.rows.push_back(row);
    }
  }
  rep.table_ms = frames ? table_ms / frames : 0;
  return rep;
}

namespace {
struct Agg {
  std::size_t n = 0, loc = 0, ok = 0;
  double err = 0, p = 0, r = 0;
  std::vector<double> errs;
  void add(const Accuracy& a) {
    ++n;
    if (std::isfinite(a.centroid_error_mm)) ++loc, err += a.centroid_error_mm, errs.push_back(a.centroid_error_mm);
    ok += a.success;
    p += a.precision;
    r += a.recall;
  }
  double median() const { return grasp::median(errs); }
};
std::string fmt1(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
std::string cells(const Agg& a) {
  return fmt1(a.loc ? a.err / a.loc : NAN) + " | " + fmt1(a.median()) + " | " + std::to_string(a.ok) + "/" + std::to_string(a.n) +
         " | " + fmt1(a.n ? 100 * a.p / a.n : NAN) + " | " + fmt1(a.n ? 100 * a.r / a.n : NAN);
}
}  // namespace

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  return (*std::max_element(v.begin(), mid) + *mid) / 2;  // the lower middle is the largest below
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[rank == 0 ? 0 : std::min(rank, v.size()) - 1];
}

std::string format_bench_table(const BenchReport& rep, double success_mm) {
  std::map<std::string, std::pair<Agg, Agg>> by;
  std::vector<std::string> order;
  std::pair<Agg, Agg> total;
  for (const auto& row : rep.rows) {
    if (!by.count(row.file)) order.push_back(row.file);
    by[row.file].first.add(row.paper);
    by[row.file].second.add(row.ours);
    total.first.add(row.paper);
    total.second.add(row.ours);
  }
  std::string out = "| cloud | objects | paper mean err mm | paper median | paper success (<" + fmt1(success_mm) +
                    " mm) | paper precision % | paper recall % | ours mean err mm | ours median | ours success | ours precision % | ours recall % |\n"
                    "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& f : order)
    out += "| " + f + " | " + std::to_string(by[f].first.n) + " | " + cells(by[f].first) + " | " + cells(by[f].second) + " |\n";
  out += "| **all** | " + std::to_string(total.first.n) + " | " + cells(total.first) + " | " + cells(total.second) + " |\n";
  std::vector<double> paper_ms, ours_ms;
  for (const auto& row : rep.rows) paper_ms.push_back(row.paper_ms), ours_ms.push_back(row.ours_ms);
  auto times = [](const std::vector<double>& ms) {
    return "median " + fmt1(median(ms)) + " ms, p90 " + fmt1(quantile(ms, 0.9)) + " ms";
  };
  out += "\nPer box (" + std::to_string(rep.rows.size()) + " boxes, one thread; the table fit, " + fmt1(rep.table_ms) +
         " ms a frame, apart): paper " + times(paper_ms) + "; ours " + times(ours_ms) + ".\n";
  return out;
}

std::string format_bench_json(const BenchReport& rep) {
  JsonWriter w;
  w.begin_object().key("table_fit_ms").value(r3(rep.table_ms)).key("rows").begin_array();
  auto acc = [&](const char* k, const Accuracy& a, Failure f, double ms) {
    w.key(k).begin_object();
    if (std::isfinite(a.centroid_error_mm)) w.key("centroid_error_mm").value(r3(a.centroid_error_mm));
    else w.key("centroid_error_mm").null();
    w.key("precision").value(r3(a.precision)).key("recall").value(r3(a.recall)).key("success").value(a.success);
    w.key("failure").value(to_string(f)).key("time_ms").value(r3(ms)).end_object();
  };
  for (const auto& row : rep.rows) {
    w.begin_object().key("cloud").value(row.file).key("object").value(static_cast<std::int64_t>(row.object));
    w.key("points").value(static_cast<std::int64_t>(row.points));
    acc("paper", row.paper, row.paper_failure, row.paper_ms);
    acc("ours", row.ours, row.ours_failure, row.ours_ms);
    w.end_object();
  }
  w.end_array().end_object();
  return w.take();
}

}  // namespace imdial::grasp
