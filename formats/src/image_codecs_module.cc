// The image codecs module: OpenCV's imgcodecs behind the table in image_codecs_api.h. Built as
// libimdial_image_codecs.so and opened on first use by image_codecs.cc (see image_codecs.h why).
#include <opencv2/imgcodecs.hpp>

#include "image_codecs_api.h"

namespace {

cv::Mat read(const std::string& path, int flags) { return cv::imread(path, flags); }
cv::Mat decode(cv::InputArray buf, int flags) { return cv::imdecode(buf, flags); }
bool write(const std::string& path, cv::InputArray img, const std::vector<int>& params) {
  return cv::imwrite(path, img, params);
}
bool encode(const std::string& ext, cv::InputArray img, std::vector<uchar>& buf, const std::vector<int>& params) {
  return cv::imencode(ext, img, buf, params);
}

const imdial::image_codecs::Api kApi{imdial::image_codecs::Api::kVersion, read, decode, write, encode};

}  // namespace

extern "C" __attribute__((visibility("default"))) const imdial::image_codecs::Api* imdial_image_codecs_api() {
  return &kApi;
}
