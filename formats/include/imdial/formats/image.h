// Image files: their size, their hash, and decoding with OpenCV (EXIF orientation applied, as a
// browser and Label Studio show the image).
#pragma once

#include <filesystem>
#include <string>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"

namespace imdial {

struct ImageInfo {
  Size size;           // after EXIF orientation
  std::string sha256;  // of the file's bytes
};

// Decodes the image once; errors name the file.
Result<ImageInfo> read_image_info(const std::filesystem::path& path);

// read_image_info in two steps, for callers that hash at once and decode later or elsewhere:
// the bytes and their sha256, then the size the bytes decode to (errors name `path`).
struct ImageFile {
  std::string bytes;
  std::string sha256;
};
Result<ImageFile> read_image_file(const std::filesystem::path& path);
Result<Size> decoded_image_size(const std::string& bytes, const std::filesystem::path& path);

}  // namespace imdial
