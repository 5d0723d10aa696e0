// Pixel probes for the tests of pictures (charts, viz pages, drawings), over OpenCV images.
#pragma once

#include <cstdlib>

#include <opencv2/core.hpp>

namespace imdial::testing {

// Pixels of an 8-bit BGR image within `tol` of a BGR colour in every channel.
inline int count_colour(const cv::Mat& img, cv::Vec3b c, int tol = 40) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) < tol && std::abs(p[1] - c[1]) < tol && std::abs(p[2] - c[2]) < tol) ++n;
    }
  return n;
}

}  // namespace imdial::testing
