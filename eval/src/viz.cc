#include "imdial/eval/viz.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>  // resize

#include "imdial/eval/score.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/box.h"
#include "imdial/formats/drawing.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/formats/imdial_io.h"

namespace imdial::eval {
namespace {

struct Entry {
  std::string method, id, split, file;  // file relative to the viz folder
  double iou = -1;                      // -1 = no prediction
  bool failure = true;
  bool missing = false;
};

std::string safe_name(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  if (out.empty() || out[0] == '.') out.insert(out.begin(), '_');
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

Result<VizSummary> write_viz(const std::vector<Record>& records, const std::vector<Prediction>& predictions,
                             const Report& report, const VizOptions& o) {
  std::error_code ec;
  std::filesystem::create_directories(o.dir, ec);
  if (ec) return make_error("cannot create folder: " + ec.message(), o.dir.string());
  std::unordered_map<std::string_view, const Record*> by_id;
  for (const Record& r : records) by_id.emplace(r.id, &r);

  struct Job {
    const Record* record;
    const Prediction* prediction;  // null = missing
    std::string method;
  };
  std::vector<Job> jobs;
  for (const Prediction& p : predictions) {
    auto it = by_id.find(p.id);
    if (it != by_id.end() && std::find(report.methods.begin(), report.methods.end(), p.method) != report.methods.end())
      jobs.push_back({it->second, &p, p.method});
  }
  for (const MissingPrediction& m : report.missing) {
    auto it = by_id.find(m.id);
    if (it != by_id.end()) jobs.push_back({it->second, nullptr, m.method});
  }

  std::vector<Entry> entries;
  std::set<std::string> used;
  std::map<std::string, cv::Mat> image_cache;  // several methods share an image
  for (const Job& job : jobs) {
    const Record& rec = *job.record;
    if (auto s = check_image_file(o.dataset_file, rec, o.roots); !s) return s.error();
    const std::filesystem::path image_path = imdial::image_path(o.dataset_file, rec.image.file, o.roots);
    cv::Mat img;
    if (auto c = image_cache.find(image_path.string()); c != image_cache.end()) {
      img = c->second.clone();
    } else {
      cv::Mat loaded;
      if (std::filesystem::is_regular_file(image_path, ec)) loaded = image_codecs::imread(image_path.string(), cv::IMREAD_COLOR);
      if (loaded.empty()) return make_error("record '" + rec.id + "': cannot read image", image_path.string());
      if (rec.image.width > 0 && rec.image.height > 0 && (loaded.cols != rec.image.width || loaded.rows != rec.image.height))
        cv::resize(loaded, loaded, cv::Size(rec.image.width, rec.image.height));
      if (image_cache.size() > 64) image_cache.clear();
      image_cache[image_path.string()] = loaded;
      img = loaded.clone();
    }
    const Box& target = rec.regions[static_cast<std::size_t>(rec.target)].box;
    Entry e;
    e.method = job.method;
    e.id = rec.id;
    e.split = std::string(to_string(rec.split));
    e.missing = job.prediction == nullptr;

    // Candidates thin (the system's final set when the prediction has rounds, else the dataset's R_N).
    std::vector<Box> cands;
    if (job.prediction && !job.prediction->rounds.empty()) cands = job.prediction->rounds.back().candidates;
    else
      for (int i : rec.final_candidates()) cands.push_back(rec.regions[static_cast<std::size_t>(i)].box);
    auto smooth = [](Colour c, int thickness) { return BoxStyle{c, thickness, true, BoxPixels::kRoundedInclusive}; };
    for (const Box& c : cands) draw_box(img, c, smooth({40, 200, 230}, 1));
    // Target and prediction over a dark halo, so they show on objects of their own colour.
    draw_box(img, target, smooth({0, 0, 0}, 5));
    draw_box(img, target, smooth({40, 200, 40}, 3));
    if (job.prediction && job.prediction->box) {
      draw_box(img, *job.prediction->box, smooth({255, 255, 255}, 4));
      draw_box(img, *job.prediction->box, smooth({230, 30, 30}, 2));
      e.iou = iou(*job.prediction->box, target);
      e.failure = !is_hit(*job.prediction->box, target, o.tau);
    }

    // Caption: status line, then the dialogue.
    char status[160];
    const std::string id = fold_to_ascii(rec.id), method = fold_to_ascii(e.method);
    if (e.iou >= 0)
      std::snprintf(status, sizeof status, "%s | %s | %s | IoU %.3f | %s@%g", id.c_str(), method.c_str(), e.split.c_str(),
                    e.iou, e.failure ? "MISS" : "HIT", o.tau);
    else
      std::snprintf(status, sizeof status, "%s | %s | %s | %s", id.c_str(), method.c_str(), e.split.c_str(),
                    e.missing ? "NO PREDICTION (missing)" : "no box (null)");
    std::vector<CaptionLine> lines;
    lines.push_back({status, e.failure ? Colour{200, 30, 30} : Colour{30, 140, 30}});
    auto add = [&](const std::string& who, const std::string& what) { lines.push_back({who + what, {20, 20, 20}, true}); };
    add("user: ", rec.utterance);
    const bool own_dialogue = job.prediction && std::any_of(job.prediction->rounds.begin(), job.prediction->rounds.end(),
                                                              [](const PredictedRound& r) { return !r.question.empty(); });
    if (own_dialogue) {
      for (const PredictedRound& r : job.prediction->rounds) {
        if (!r.question.empty()) add("robot: ", r.question);
        if (!r.answer.empty()) add("user: ", r.answer);
      }
    } else {
      for (const Round& r : rec.rounds) {
        add("robot: ", r.question);
        add("user: ", r.answer);
      }
    }
    lines.push_back({"green: target   red: prediction   thin: candidates", {110, 110, 110}});
    // Larger type than run --draw's, wrapped, and ASCII only (the ids and utterances are any UTF-8).
    const cv::Mat canvas = with_caption_band(img, lines, {0.5, 20, 8, 10, true});

    std::string name = safe_name(e.method) + "/" + safe_name(rec.id);
    for (int k = 2; used.count(name); ++k) name = safe_name(e.method) + "/" + safe_name(rec.id) + "-" + std::to_string(k);
    used.insert(name);
    e.file = name + ".png";
    std::filesystem::create_directories(o.dir / safe_name(e.method), ec);
    if (ec) return make_error("cannot create folder: " + ec.message(), (o.dir / safe_name(e.method)).string());
    if (auto s = write_png(canvas, o.dir / e.file); !s) return s.error();
    entries.push_back(std::move(e));
  }

  // Failures first, then by method and id.
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    if (a.failure != b.failure) return a.failure;
    if (a.method != b.method) return a.method < b.method;
    return a.id < b.id;
  });
  VizSummary summary;
  summary.images = entries.size();
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>imdial eval: dialogues</title>\n"
      "<style>body{font-family:sans-serif;margin:1em}table{border-collapse:collapse}td,th{padding:4px 8px;"
      "border-bottom:1px solid #ddd;text-align:left;vertical-align:top}.miss{color:#c00}.hit{color:#070}"
      "img{max-width:480px}</style></head><body>\n";
  for (const Entry& e : entries) summary.failures += e.failure;
  char tau_text[32];
  std::snprintf(tau_text, sizeof tau_text, "%g", o.tau);
  html += "<h1>imdial eval: " + std::to_string(entries.size()) + " dialogues, " + std::to_string(summary.failures) +
          " failures at IoU " + tau_text + "</h1>\n";
  html += "<p>Failures first. Green: target, red: prediction, thin: candidates.</p>\n<table>\n"
          "<tr><th>#</th><th>result</th><th>method</th><th>id</th><th>split</th><th>IoU</th><th>image</th></tr>\n";
  std::size_t i = 0;
  for (const Entry& e : entries) {
    char iou_text[32] = "-";
    if (e.iou >= 0) std::snprintf(iou_text, sizeof iou_text, "%.3f", e.iou);
    const char* result = e.missing ? "missing" : (e.failure ? "miss" : "hit");
    html += "<tr><td>" + std::to_string(++i) + "</td><td class=\"" + (e.failure ? "miss" : "hit") + "\">" + result +
            "</td><td>" + html_escape(e.method) + "</td><td>" + html_escape(e.id) + "</td><td>" + e.split + "</td><td>" +
            iou_text + "</td><td><a href=\"" + html_escape(e.file) + "\"><img loading=\"lazy\" src=\"" +
            html_escape(e.file) + "\" alt=\"" + html_escape(e.id) + "\"></a></td></tr>\n";
  }
  html += "</table>\n</body></html>\n";
  if (auto s = write_file_atomically(o.dir / "index.html", html); !s) return s.error();
  return summary;
}

}  // namespace imdial::eval
