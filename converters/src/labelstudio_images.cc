// The ingest's files (labelstudio_images.h): image references resolved under --images, the image
// facts cache with its decoder thread, and a worker's image and cloud resolution.
#include "labelstudio_images.h"

#include <algorithm>

#include "imdial/formats/image.h"

namespace imdial::converters::ls {

// ---------------------------------------------------------------------------------------------
// Image references (converters/LABELSTUDIO.md, "Image references").

std::string url_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%' && i + 2 < text.size() && hex(text[i + 1]) >= 0 && hex(text[i + 2]) >= 0) {
      out += static_cast<char>(hex(text[i + 1]) * 16 + hex(text[i + 2]));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

namespace {

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

std::string basename_of(std::string_view path) {
  auto slash = path.find_last_of('/');
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

// "1f2e3d4c-scene.png" -> "scene.png" (Label Studio's upload prefix, LS PR #1426).
std::string strip_upload_prefix(const std::string& name) {
  if (name.size() > 9 && name[8] == '-' &&
      std::all_of(name.begin(), name.begin() + 8, [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); }))
    return name.substr(9);
  return name;
}

struct Parsed {
  enum class Kind { kUpload, kLocalFiles, kBucket, kHttp, kPlain } kind = Kind::kPlain;
  std::string project;  // upload project id, or bucket
  std::string path;     // upload name, local path, bucket key, URL path, or the plain reference
};

Parsed parse_reference(std::string_view ref) {
  Parsed p;
  if (starts_with(ref, "/data/upload/")) {
    std::string_view rest = ref.substr(13);
    auto slash = rest.find('/');
    p.kind = Parsed::Kind::kUpload;
    if (slash != std::string_view::npos) {
      p.project = std::string(rest.substr(0, slash));
      rest = rest.substr(slash + 1);
    }
    p.path = url_decode(rest);
    return p;
  }
  if (auto d = ref.find("/data/local-files/"); d != std::string_view::npos) {
    auto q = ref.find("d=", d);
    if (q != std::string_view::npos) {
      std::string_view v = ref.substr(q + 2);
      if (auto amp = v.find('&'); amp != std::string_view::npos) v = v.substr(0, amp);
      p.kind = Parsed::Kind::kLocalFiles;
      p.path = url_decode(v);
      while (!p.path.empty() && p.path[0] == '/') p.path.erase(0, 1);
      return p;
    }
  }
  for (std::string_view scheme : {"s3://", "gs://", "azure-blob://", "gcs://"}) {
    if (starts_with(ref, scheme)) {
      std::string_view rest = ref.substr(scheme.size());
      auto slash = rest.find('/');
      p.kind = Parsed::Kind::kBucket;
      p.project = std::string(rest.substr(0, slash));
      p.path = slash == std::string_view::npos ? std::string() : url_decode(rest.substr(slash + 1));
      return p;
    }
  }
  for (std::string_view scheme : {"http://", "https://"}) {
    if (starts_with(ref, scheme)) {
      std::string_view rest = ref.substr(scheme.size());
      auto slash = rest.find('/');
      rest = slash == std::string_view::npos ? std::string_view() : rest.substr(slash + 1);
      if (auto q = rest.find_first_of("?#"); q != std::string_view::npos) rest = rest.substr(0, q);
      p.kind = Parsed::Kind::kHttp;
      p.path = url_decode(rest);
      return p;
    }
  }
  p.path = std::string(ref);
  return p;
}

}  // namespace

std::string image_local_name(std::string_view reference) {
  Parsed p = parse_reference(reference);
  if (p.kind == Parsed::Kind::kUpload) return strip_upload_prefix(basename_of(p.path));
  return p.path;
}

std::vector<std::filesystem::path> image_candidates(std::string_view reference, const std::filesystem::path& dir) {
  Parsed p = parse_reference(reference);
  std::vector<std::string> rel;
  const std::string base = basename_of(p.path);
  switch (p.kind) {
    case Parsed::Kind::kUpload:
      if (!p.project.empty()) rel.push_back(p.project + "/" + p.path);
      rel.push_back(p.path);
      rel.push_back(strip_upload_prefix(base));
      break;
    case Parsed::Kind::kLocalFiles:
    case Parsed::Kind::kHttp:
      rel.push_back(p.path);
      rel.push_back(base);
      break;
    case Parsed::Kind::kBucket:
      rel.push_back(p.project + "/" + p.path);
      rel.push_back(p.path);
      rel.push_back(base);
      break;
    case Parsed::Kind::kPlain: {
      // An absolute path is tried as it is (first, below), then under the images folder: Label
      // Studio's own tests refer to images as "/image1".
      std::string under = p.path;
      under.erase(0, under.find_first_not_of('/'));
      rel.push_back(under);
      rel.push_back(base);
      break;
    }
  }
  // A name without an extension ("/image1") may be the file with one.
  if (!base.empty() && base.find('.') == std::string::npos)
    for (const char* ext : {".png", ".jpg", ".jpeg"}) rel.push_back(base + ext);
  std::vector<std::filesystem::path> out;
  if (p.kind == Parsed::Kind::kPlain && std::filesystem::path(p.path).is_absolute()) out.emplace_back(p.path);
  for (const std::string& r : rel) {
    if (r.empty()) continue;
    std::filesystem::path rp(r);
    // A reference never leaves the images folder.
    if (std::any_of(rp.begin(), rp.end(), [](const std::filesystem::path& c) { return c == ".."; })) continue;
    std::filesystem::path full = dir / rp;
    if (std::find(out.begin(), out.end(), full) == out.end()) out.push_back(full);
  }
  return out;
}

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
    c.file = image_local_name(reference);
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
