// What chart.cc and drawing.cc share (private to formats): the one font, text measured and
// drawn, our colours as OpenCV's BGR, an image as PNG bytes.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "imdial/formats/colour.h"
#include "imdial/formats/error.h"

namespace imdial::raster {

cv::Scalar bgr(Colour c);

// Hershey simplex, the font of every picture imdial draws (it has ASCII glyphs only).
cv::Size text_size(const std::string& text, double scale, int thickness = 1);
// Text with the left end of its baseline at `origin`.
void put_text(cv::Mat& image, const std::string& text, cv::Point origin, double scale, Colour colour,
              int thickness = 1, bool antialiased = true);

Result<std::string> encode_png(const cv::Mat& image);

}  // namespace imdial::raster
