// The ingest's files (labelstudio_images.h): image references resolved under --images, the image
// facts cache with its decoder thread, and a worker's image and cloud resolution.
#include "labelstudio_images.h"

#include <algorithm>

#include "imdial/formats/image.h"

namespace imdial::converters::ls {

// ---------------------------------------------------------------------------------------------
// The image facts cache.

ImageFactsCache::~ImageFactsCache() {
  {
    std::lock_guard lock(mu_);
    closing_ = true;
  }
  work_.notify_all();
  if (decoder_.joinable()) decoder_.join();
}

ImageFactsCache::Entry ImageFactsCache::get(const std::filesystem::path& path) {
  std::promise<Entry> promise;
  std::shared_future<Entry> result;
  bool mine = false;
  {
    std::lock_guard lock(mu_);
    auto [it, added] = images_.try_emplace(path.string());
    if (added) {
      it->second = promise.get_future().share();
      mine = true;
    }
    result = it->second;
  }
  if (mine) promise.set_value(read(path));
  return result.get();
}

ImageFactsCache::Entry ImageFactsCache::read(const std::filesystem::path& path) {
  auto file = read_image_file(path);
  if (!file) return file.error();
  auto image = std::make_shared<Image>();
  image->sha256 = std::move(file->sha256);
  Job job{std::move(file->bytes), path, {}};
  image->size = job.size.get_future().share();
  {
    std::lock_guard lock(mu_);
    jobs_.push_back(std::move(job));
    if (!decoder_.joinable()) decoder_ = std::thread([this] { decode_all(); });
  }
  work_.notify_one();
  return std::shared_ptr<const Image>(std::move(image));
}

void ImageFactsCache::decode_all() {
  std::unique_lock lock(mu_);
  while (true) {
    work_.wait(lock, [&] { return closing_ || !jobs_.empty(); });
    if (jobs_.empty()) return;
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    try {
      job.size.set_value(decoded_image_size(job.bytes, job.path));
    } catch (...) {  // the codecs cannot be loaded, or out of memory: whoever waits rethrows it
      job.size.set_exception(std::current_exception());
    }
    lock.lock();
  }
}

// ---------------------------------------------------------------------------------------------
// One worker's image and cloud resolution.

namespace {

// "a, b, c": the paths a file reference was looked for at, for "not found" messages.
std::string tried_paths(const std::vector<std::filesystem::path>& candidates) {
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.string();
  return tried;
}

}  // namespace

TaskFiles::TaskFiles(const IngestOptions& options, const LabelStudioMapping& mapping, ImageFactsCache& images)
    : opt_(options), map_(mapping), images_(images) {
  if (!opt_.output.empty()) out_dir_ = std::filesystem::absolute(opt_.output).parent_path();
  else out_dir_ = std::filesystem::current_path();
}

// Resolution, the relative path and the decode happen once per distinct reference.
Result<const TaskFiles::ResolvedImage*> TaskFiles::image(const std::string& reference, const std::string& where) {
  if (auto hit = refs_.find(reference); hit != refs_.end()) return &hit->second;
  auto cands = image_candidates(reference, opt_.images_dir);
  for (const auto& c : cands) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec)) {
      auto image = images_.get(c);  // each image opened once
      if (!image) return image.error();
      return &refs_.emplace(reference, ResolvedImage{record_file(c), *image, c}).first->second;
    }
  }
  return make_error("image '" + reference + "' not found under --images (tried " + tried_paths(cands) + ")",
                    where + ": data." + map_.image_key);
}

Result<TaskFiles::CloudLookup> TaskFiles::cloud(simdjson::dom::element data, const std::string& image_reference,
                                                const ResolvedImage* image, const std::string& where) const {
  simdjson::dom::element value;
  CloudLookup out;
  if (data.at_key(map_.cloud_key).get(value) != simdjson::SUCCESS || value.is_null()) return out;
  const std::string field = where + ": data." + map_.cloud_key;
  std::string_view reference;
  if (value.get(reference) != simdjson::SUCCESS || reference.empty())
    return make_error("not a non-empty string (the point cloud reference), got " + std::string(json_type_name(value)),
                      field);
  CloudRef c;
  c.format = map_.cloud_format;
  c.intrinsics = map_.cloud_intrinsics;
  c.depth_scale = map_.cloud_depth_scale;
  if (opt_.images_dir.empty() && opt_.clouds_dir.empty()) {
    c.file = opt_.no_images ? std::string(reference) : image_local_name(reference);
    out.cloud = std::move(c);
    return out;
  }
  std::vector<std::filesystem::path> cands;
  auto add = [&](const std::filesystem::path& p) {
    if (std::find(cands.begin(), cands.end(), p) == cands.end()) cands.push_back(p);
  };
  if (!opt_.clouds_dir.empty())
    for (auto& p : image_candidates(reference, opt_.clouds_dir)) add(p);
  if (image) {
    // "a/images/x.png" and "a/scenes/x.pcd" in the export: the cloud is "../scenes/x.pcd" from
    // the image, wherever --images put it (the bundled sample's layout).
    const std::filesystem::path from = std::filesystem::path(image_local_name(image_reference)).parent_path();
    const std::filesystem::path to(image_local_name(reference));
    if (!to.is_absolute() && !from.is_absolute()) add((image->path.parent_path() / to.lexically_relative(from)).lexically_normal());
    add(image->path.parent_path() / to.filename());
  }
  if (!opt_.images_dir.empty())
    for (auto& p : image_candidates(reference, opt_.images_dir)) add(p);
  for (const auto& p : cands) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) {
      c.file = record_file(p);
      out.cloud = std::move(c);
      return out;
    }
  }
  out.missing = "point cloud '" + std::string(reference) + "' not found under " +
                (opt_.clouds_dir.empty() ? "--images" : "--clouds, --images") +
                " or beside the image (tried " + tried_paths(cands) + ")";
  return out;
}

std::string TaskFiles::record_file(const std::filesystem::path& resolved) const {
  std::error_code ec;
  auto rel = std::filesystem::relative(std::filesystem::absolute(resolved), out_dir_, ec);
  return ec || rel.empty() ? resolved.string() : rel.generic_string();
}

}  // namespace imdial::converters::ls
