#include "imdial/formats/image.h"
#include "imdial/formats/input_file.h"

#include <opencv2/imgcodecs.hpp>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/hash.h"
#include "imdial/formats/image_codecs.h"

namespace imdial {

Result<ImageFile> read_image_file(const std::filesystem::path& path) {
  auto bytes = read_input(path, "an image file");
  if (!bytes) return bytes.error();
  ImageFile f;
  f.sha256 = sha256_hex(*bytes);
  f.bytes = std::move(*bytes);
  return f;
}

Result<Size> decoded_image_size(const std::string& b, const std::filesystem::path& path) {
  cv::Mat img;
  try {
    // IMREAD_COLOR applies the EXIF orientation (IMREAD_IGNORE_ORIENTATION is not set).
    img = image_codecs::imdecode(cv::Mat(1, static_cast<int>(b.size()), CV_8UC1, const_cast<char*>(b.data())),
                                 cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty()) {
    return file_error(path.string(), "cannot decode image (not a PNG/JPEG file, or corrupt)");
  }
  return Size{img.cols, img.rows};
}

Result<ImageInfo> read_image_info(const std::filesystem::path& path) {
  auto file = read_image_file(path);
  if (!file) return file.error();
  auto size = decoded_image_size(file->bytes, path);
  if (!size) return size.error();
  return ImageInfo{*size, std::move(file->sha256)};
}

}  // namespace imdial
