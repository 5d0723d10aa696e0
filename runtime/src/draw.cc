#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/runtime/run.h"

namespace imdial::runtime {

namespace {
cv::Rect rect(const Box& b) {
  return cv::Rect(cv::Point(static_cast<int>(std::lround(b.x1)), static_cast<int>(std::lround(b.y1))),
                  cv::Point(static_cast<int>(std::lround(b.x2)), static_cast<int>(std::lround(b.y2))));
}
}  // namespace

Status draw_trace(const Trace& trace, const Record& record, const std::filesystem::path& image,
                  const std::filesystem::path& output) {
  cv::Mat img = image_codecs::imread(image.string(), cv::IMREAD_COLOR);
  if (img.empty()) {
    Error e = make_error("cannot read the image to draw on", "record " + record.id);
    e.file = image.string();
    return e;
  }
  const std::vector<Box>& cands = trace.rounds.empty() ? trace.proposals : trace.rounds.back().candidates;
  for (const Box& b : cands) cv::rectangle(img, rect(b), cv::Scalar(160, 160, 160), 1);
  for (const RoundTrace& r : trace.rounds)
    if (r.asked >= 0) cv::rectangle(img, rect(r.candidates[r.asked]), cv::Scalar(255, 120, 0), 1);
  if (trace.target) cv::rectangle(img, rect(*trace.target), cv::Scalar(0, 200, 0), 2);
  if (trace.box) cv::rectangle(img, rect(*trace.box), cv::Scalar(0, 0, 255), 2);
  std::vector<std::string> lines = {"you: " + record.utterance};
  for (const RoundTrace& r : trace.rounds) {
    if (r.question.empty()) continue;
    lines.push_back("robot: " + r.question);
    lines.push_back("you: " + r.answer);
  }
  const int band = 18 * static_cast<int>(lines.size()) + 8;
  cv::Mat canvas(img.rows + band, img.cols, img.type(), cv::Scalar(255, 255, 255));
  img.copyTo(canvas(cv::Rect(0, 0, img.cols, img.rows)));
  for (std::size_t i = 0; i < lines.size(); ++i)
    cv::putText(canvas, lines[i], cv::Point(6, img.rows + 18 * static_cast<int>(i + 1)), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  std::vector<unsigned char> png;
  if (!image_codecs::imencode(".png", canvas, png)) return make_error("cannot encode the drawing", output.string());
  return write_file_atomically(output, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace imdial::runtime
