#include "imdial/formats/image_codecs.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

#include "image_codecs_api.h"
#include "imdial/formats/install_layout.h"

namespace imdial::image_codecs {
namespace {

// Opened once per process, by the first caller; later calls reuse the table (or the failure).
const Api& api() {
  static std::once_flag once;
  static const Api* table = nullptr;
  static std::string failure;
  std::call_once(once, [] {
    const std::string path = image_codecs_module().string();
    void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      failure = "cannot load the image codecs module '" + path + "': " + (why ? why : "unknown reason") +
                " (it is installed beside the program as lib/imdial/...; or set IMDIAL_IMAGE_CODECS to its path)";
      return;
    }
    auto entry = reinterpret_cast<const Api* (*)()>(dlsym(handle, "imdial_image_codecs_api"));
    const Api* t = entry ? entry() : nullptr;
    if (!t || t->version != Api::kVersion) {
      failure = "'" + path + "' is not an image codecs module of this build (rebuild it)";
      return;
    }
    table = t;  // the handle stays open for the life of the process
  });
  if (!table) throw ImageCodecsUnavailable(failure);
  return *table;
}

}  // namespace

cv::Mat imread(const std::string& path, int flags) { return api().imread(path, flags); }
cv::Mat imdecode(cv::InputArray buf, int flags) { return api().imdecode(buf, flags); }
bool imwrite(const std::string& path, cv::InputArray img, const std::vector<int>& params) {
  return api().imwrite(path, img, params);
}
bool imencode(const std::string& ext, cv::InputArray img, std::vector<uchar>& buf, const std::vector<int>& params) {
  return api().imencode(ext, img, buf, params);
}

}  // namespace imdial::image_codecs
