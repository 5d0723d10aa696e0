// The ingest's files: where a task's image and cloud references point under --images/--clouds
// (converters/LABELSTUDIO.md, "Image references"), and each image file read, hashed and decoded
// once per run.
#pragma once

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include "imdial/formats/labelstudio_reference.h"
#include "labelstudio_stream.h"

namespace imdial::converters::ls {

// Image references are formats' (labelstudio_reference.h): every command resolves them alike.
inline std::vector<std::filesystem::path> image_candidates(std::string_view reference, const std::filesystem::path& images_dir) {
  return labelstudio_image_candidates(reference, images_dir);
}
inline std::string image_local_name(std::string_view reference) { return labelstudio_local_name(reference); }
using ::imdial::url_decode;

// Image facts (sha256, decoded size) by resolved path, shared by the worker threads. Each file is
// read and hashed once, by the first thread that needs it, while the others wait for it. Its
// decode (OpenCV, for the size after EXIF orientation) runs on a decoder thread of the cache's
// own: the first decode loads OpenCV's codecs (~0.15 s, formats/image_codecs.h), and on a worker
// it held up every worker. A record whose export gives the size is checked against the decoded
// size when it is committed; one without waits for the decode.
class ImageFactsCache {
 public:
  struct Image {
    std::string sha256;
    std::shared_future<Result<Size>> size;
  };
  using Entry = Result<std::shared_ptr<const Image>>;

  ~ImageFactsCache();
  Entry get(const std::filesystem::path& path);

 private:
  struct Job {
    std::string bytes;
    std::filesystem::path path;
    std::promise<Result<Size>> size;
  };
  Entry read(const std::filesystem::path& path);
  void decode_all();

  std::mutex mu_;
  std::condition_variable work_;
  std::unordered_map<std::string, std::shared_future<Entry>> images_;
  std::deque<Job> jobs_;
  bool closing_ = false;
  std::thread decoder_;
};

// One worker's view of the files: resolves image and cloud references (each image reference once)
// and names them as the record does, relative to the output file's folder.
class TaskFiles {
 public:
  struct ResolvedImage {
    std::string file;  // as the record names it
    std::shared_ptr<const ImageFactsCache::Image> image;
    std::filesystem::path path;  // where it was found
  };
  // The outcome of resolving data[cloud_key].
  struct CloudLookup {
    std::optional<CloudRef> cloud;  // absent: no reference, or not found
    std::string missing;            // when not found: "point cloud 'X' not found ... (tried ...)"
  };

  TaskFiles(const IngestOptions& options, const LabelStudioMapping& mapping, ImageFactsCache& images);

  // The resolved image, kept until the worker ends. `where` + ": data." + the key names the
  // field, in messages only.
  Result<const ResolvedImage*> image(const std::string& reference, const std::string& where);
  // data[cloud_key]: absent = no cloud; otherwise a reference looked for under --clouds, then
  // beside the image (where the image's and the cloud's references place them relative to each
  // other, then the image's folder), then under --images. A cloud is optional in IM-Dial: one that
  // is not found is `missing` (the caller warns, or fails under --strict); a reference that is
  // not a string is an error. `image` is the task's resolved image (nullptr without --images).
  Result<CloudLookup> cloud(simdjson::dom::element data, const std::string& image_reference, const ResolvedImage* image,
                            const std::string& where) const;

 private:
  std::string record_file(const std::filesystem::path& resolved) const;

  const IngestOptions& opt_;
  const LabelStudioMapping& map_;
  ImageFactsCache& images_;
  std::filesystem::path out_dir_;
  std::unordered_map<std::string, ResolvedImage> refs_;  // by reference
};

}  // namespace imdial::converters::ls
