#include "imdial/formats/drawing.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "imdial/formats/atomic_file.h"
#include "raster.h"

namespace imdial {
namespace {

cv::Point rounded(double x, double y) {
  return {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))};
}

// Greedy word wrap at single spaces to a pixel width (a word wider than it stays whole).
std::vector<std::string> wrap(const std::string& text, int width, double scale) {
  std::vector<std::string> lines;
  std::string cur;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = text.find(' ', i);
    if (j == std::string::npos) j = text.size();
    const std::string word = text.substr(i, j - i);
    const std::string trial = cur.empty() ? word : cur + " " + word;
    if (!cur.empty() && raster::text_size(trial, scale).width > width) {
      lines.push_back(cur);
      cur = word;
    } else {
      cur = trial;
    }
    i = j + 1;
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

}  // namespace

void draw_box(cv::Mat& image, const Box& b, const BoxStyle& s) {
  const cv::Scalar colour = raster::bgr(s.colour);
  const int line = s.antialiased ? cv::LINE_AA : cv::LINE_8;
  switch (s.pixels) {
    case BoxPixels::kRoundedInclusive:
      cv::rectangle(image, rounded(b.x1, b.y1), rounded(b.x2, b.y2), colour, s.thickness, line);
      break;
    case BoxPixels::kRoundedHalfOpen:
      cv::rectangle(image, cv::Rect(rounded(b.x1, b.y1), rounded(b.x2, b.y2)), colour, s.thickness, line);
      break;
    case BoxPixels::kTruncatedInclusive:
      cv::rectangle(image, cv::Point(int(b.x1), int(b.y1)), cv::Point(int(b.x2), int(b.y2)), colour, s.thickness, line);
      break;
  }
}

void draw_text(cv::Mat& image, const std::string& text, int x, int baseline, double font_scale, Colour colour,
               bool antialiased) {
  raster::put_text(image, text, {x, baseline}, font_scale, colour, 1, antialiased);
}

cv::Mat with_caption_band(const cv::Mat& image, const std::vector<CaptionLine>& lines, const CaptionStyle& s) {
  std::vector<std::pair<std::string, Colour>> rows;
  for (const CaptionLine& l : lines) {
    std::string text = s.ascii_only ? fold_to_ascii(l.text) : l.text;
    if (!l.wrap) {
      rows.emplace_back(std::move(text), l.colour);
      continue;
    }
    for (std::string& w : wrap(text, image.cols - 2 * s.left, s.font_scale)) rows.emplace_back(std::move(w), l.colour);
  }
  const int n = static_cast<int>(rows.size());
  cv::Mat canvas(image.rows + s.padding + s.line_height * n, image.cols, image.type(), cv::Scalar(255, 255, 255));
  image.copyTo(canvas(cv::Rect(0, 0, image.cols, image.rows)));
  for (int i = 0; i < n; ++i)
    raster::put_text(canvas, rows[static_cast<std::size_t>(i)].first, {s.left, image.rows + s.line_height * (i + 1)},
                     s.font_scale, rows[static_cast<std::size_t>(i)].second);
  return canvas;
}

std::string fold_to_ascii(std::string_view text) {
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x80 && (c & 0xC0) == 0x80) continue;  // continuation byte of a multi-byte character
    out += (c >= 0x20 && c < 0x7F) ? static_cast<char>(c) : '?';
  }
  return out;
}

Status write_png(const cv::Mat& image, const std::filesystem::path& path) {
  auto png = raster::encode_png(image);
  if (!png) {
    png.error().file = path.string();
    return png.error();
  }
  return write_file_atomically(path, *png);
}

}  // namespace imdial
