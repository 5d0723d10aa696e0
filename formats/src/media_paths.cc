#include "imdial/formats/media_paths.h"

#include "imdial/formats/imdial_io.h"
#include "imdial/formats/labelstudio_reference.h"

namespace imdial {
namespace {

std::filesystem::path under(const std::filesystem::path& dataset_file, const std::string& file,
                            const std::filesystem::path& root) {
  // A Label Studio reference (a dataset ingested with --no-images) resolves under the root as the
  // ingest resolves it under --images: the first candidate that is a file (else the first, for the
  // message).
  if (is_labelstudio_reference(file)) {
    if (root.empty()) return std::filesystem::path(file);
    const auto candidates = labelstudio_image_candidates(file, root);
    for (const auto& c : candidates) {
      std::error_code ec;
      if (std::filesystem::is_regular_file(c, ec)) return c;
    }
    return candidates.empty() ? root / labelstudio_local_name(file) : candidates.front();
  }
  std::filesystem::path p(file);
  if (p.is_absolute() || root.empty()) return resolve_relative(dataset_file, file);
  return root / p;
}

Status check_file(const std::filesystem::path& resolved, const Record& record, const std::string& stored,
                  const char* kind, const char* field, const char* option, bool root_given) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(resolved, ec)) return {};
  if (is_labelstudio_reference(stored))
    return make_error("record '" + record.id + "': " + kind + " '" + stored + "' is a Label Studio reference, not a local file" +
                          (root_given ? " (not found under " + std::string(option) + ": tried " + resolved.string() + ")"
                                      : std::string(" (ingested with --no-images): give ") + option + " DIR, the folder holding them"),
                      field);
  std::string m = "record '" + record.id + "': " + kind + " '" + stored + "' not found at " + resolved.string();
  if (!std::filesystem::path(stored).is_absolute())
    m += root_given ? std::string(" (under ") + option + ")"
                    : std::string(" (relative paths are relative to the dataset's folder: give ") + option +
                          " DIR where they are now, or rewrite them with `imdial relocate`)";
  return make_error(std::move(m), field);
}

}  // namespace

std::filesystem::path image_path(const std::filesystem::path& dataset_file, const std::string& file,
                                 const MediaRoots& roots) {
  return under(dataset_file, file, roots.images);
}

std::filesystem::path cloud_path(const std::filesystem::path& dataset_file, const std::string& file,
                                 const MediaRoots& roots) {
  return under(dataset_file, file, roots.clouds.empty() ? roots.images : roots.clouds);
}

Status check_image_file(const std::filesystem::path& dataset_file, const Record& record, const MediaRoots& roots) {
  return check_file(image_path(dataset_file, record.image.file, roots), record, record.image.file, "image", "image.file",
                    "--image-root", !roots.images.empty());
}

Status check_cloud_file(const std::filesystem::path& dataset_file, const Record& record, const MediaRoots& roots) {
  if (!record.cloud) return {};
  return check_file(cloud_path(dataset_file, record.cloud->file, roots), record, record.cloud->file, "cloud", "cloud.file",
                    roots.clouds.empty() && !roots.images.empty() ? "--image-root" : "--cloud-root",
                    !roots.clouds.empty() || !roots.images.empty());
}

std::filesystem::path real_path(const std::filesystem::path& path) {
  std::error_code ec;
  const auto abs = std::filesystem::absolute(path.empty() ? "." : path, ec);
  auto real = std::filesystem::weakly_canonical(abs, ec);
  return ec ? abs.lexically_normal() : real;
}

std::string path_from(const std::filesystem::path& folder, const std::filesystem::path& target) {
  const auto t = real_path(target);
  const auto base = real_path(folder);
  auto rel = t.lexically_relative(base);
  return rel.empty() ? t.string() : rel.generic_string();
}

std::string rebase_path(const std::filesystem::path& from_file, const std::filesystem::path& to_file, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute() || from_file.empty() || to_file.empty() ||
      is_labelstudio_reference(path))
    return path;
  return path_from(std::filesystem::absolute(to_file).parent_path(), resolve_relative(std::filesystem::absolute(from_file), path));
}

void rebase_record_paths(Record& r, const std::filesystem::path& from_file, const std::filesystem::path& to_file) {
  r.image.file = rebase_path(from_file, to_file, r.image.file);
  if (r.cloud) r.cloud->file = rebase_path(from_file, to_file, r.cloud->file);
}

std::vector<Error> relocate_dataset(const RelocateOptions& o, std::size_t* count) {
  const std::filesystem::path to = o.output.parent_path();
  return map_imdial_file(o.input, o.output, [&](Record& r) -> Status {
    // Label Studio references (--no-images) are no paths relative to the dataset: left as they are.
    if (!is_labelstudio_reference(r.image.file))
      if (auto s = check_image_file(o.input, r, o.roots); !s) return s;
    if (r.cloud && !is_labelstudio_reference(r.cloud->file))
      if (auto s = check_cloud_file(o.input, r, o.roots); !s) return s;
    if (!std::filesystem::path(r.image.file).is_absolute() && !is_labelstudio_reference(r.image.file))
      r.image.file = path_from(to, image_path(o.input, r.image.file, o.roots));
    if (r.cloud && !std::filesystem::path(r.cloud->file).is_absolute() && !is_labelstudio_reference(r.cloud->file))
      r.cloud->file = path_from(to, cloud_path(o.input, r.cloud->file, o.roots));
    return {};
  }, count);
}

}  // namespace imdial
