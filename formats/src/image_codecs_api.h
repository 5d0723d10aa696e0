#pragma once
// The table the image codecs module hands to image_codecs.cc (both sides compile this header, so
// the compiler checks the signatures; kVersion guards against a stale module from another build).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace imdial::image_codecs {

struct Api {
  static constexpr int kVersion = 1;
  int version = kVersion;
  cv::Mat (*imread)(const std::string& path, int flags);
  cv::Mat (*imdecode)(cv::InputArray buf, int flags);
  bool (*imwrite)(const std::string& path, cv::InputArray img, const std::vector<int>& params);
  bool (*imencode)(const std::string& ext, cv::InputArray img, std::vector<uchar>& buf, const std::vector<int>& params);
};

}  // namespace imdial::image_codecs

// The module's one exported symbol.
extern "C" const imdial::image_codecs::Api* imdial_image_codecs_api();
