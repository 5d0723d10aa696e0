#pragma once
// OpenCV's image codecs (imread, imdecode, imwrite, imencode), same names and meanings, loaded on
// first use. Debian's libopencv_imgcodecs links GDAL, GDCM, HEIF and ~120 other shared libraries;
// loading them cost ~0.13 s at the start of every imdial command, most of which never touch an
// image. The codecs live in a small module (libimdial_image_codecs.so) that links OpenCV's and is
// opened with dlopen the first time one of these is called. It is looked for beside the program
// (install_layout.h: LIBDIR/imdial, installed or in the build tree), or at $IMDIAL_IMAGE_CODECS
// when set. When it cannot be loaded these
// throw ImageCodecsUnavailable, naming the path and the loader's reason.
//
// Libraries call these, never cv::imread & co. directly: they do not link libopencv_imgcodecs, so
// a direct call fails to link. The IMREAD_* / IMWRITE_* flags still come from
// <opencv2/imgcodecs.hpp> (enums only).
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace imdial::image_codecs {

struct ImageCodecsUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

cv::Mat imread(const std::string& path, int flags);
cv::Mat imdecode(cv::InputArray buf, int flags);
bool imwrite(const std::string& path, cv::InputArray img, const std::vector<int>& params = {});
bool imencode(const std::string& ext, cv::InputArray img, std::vector<uchar>& buf,
              const std::vector<int>& params = {});

}  // namespace imdial::image_codecs
