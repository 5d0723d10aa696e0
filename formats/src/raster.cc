#include "raster.h"

#include <vector>

#include <opencv2/imgproc.hpp>

#include "imdial/formats/image_codecs.h"

namespace imdial::raster {

cv::Scalar bgr(Colour c) { return cv::Scalar(c.b, c.g, c.r); }

cv::Size text_size(const std::string& text, double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
}

void put_text(cv::Mat& image, const std::string& text, cv::Point origin, double scale, Colour colour, int thickness,
              bool antialiased) {
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, bgr(colour), thickness,
              antialiased ? cv::LINE_AA : cv::LINE_8);
}

Result<std::string> encode_png(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (!image_codecs::imencode(".png", image, bytes)) return make_error("cannot encode PNG");
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

}  // namespace imdial::raster
