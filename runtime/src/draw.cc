#include <opencv2/imgcodecs.hpp>

#include "imdial/formats/drawing.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/runtime/run.h"

namespace imdial::runtime {

Status draw_trace(const Trace& trace, const Record& record, const std::filesystem::path& image,
                  const std::filesystem::path& output) {
  cv::Mat img = image_codecs::imread(image.string(), cv::IMREAD_COLOR);
  if (img.empty()) {
    Error e = make_error("cannot read the image to draw on", "record " + record.id);
    e.file = image.string();
    return e;
  }
  // Half-open, not smoothed: the pictures run --draw has always made.
  auto style = [](Colour c, int thickness) { return BoxStyle{c, thickness, false, BoxPixels::kRoundedHalfOpen}; };
  const std::vector<Box>& cands = trace.rounds.empty() ? trace.proposals : trace.rounds.back().candidates;
  for (const Box& b : cands) draw_box(img, b, style({160, 160, 160}, 1));
  for (const RoundTrace& r : trace.rounds)
    if (r.asked >= 0) draw_box(img, r.candidates[r.asked], style({0, 120, 255}, 1));
  if (trace.target) draw_box(img, *trace.target, style({0, 200, 0}, 2));
  if (trace.box) draw_box(img, *trace.box, style({255, 0, 0}, 2));
  std::vector<CaptionLine> lines = {{"you: " + record.utterance}};
  for (const RoundTrace& r : trace.rounds) {
    if (r.question.empty()) continue;
    lines.push_back({"robot: " + r.question});
    lines.push_back({"you: " + r.answer});
  }
  return write_png(with_caption_band(img, lines), output);
}

}  // namespace imdial::runtime
