// Where a record's image and cloud files are. Their paths are stored relative to the folder of
// the dataset file (or absolute), so a dataset copied without its files keeps validating while
// its pixels are out of reach. Every command that opens them takes --image-root DIR (the folder
// the paths are relative to now) and --cloud-root DIR; `imdial relocate` rewrites the paths for a
// new location instead. formats/IMDIAL.md, "Paths".
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/record.h"

namespace imdial {

struct MediaRoots {
  std::filesystem::path images;  // --image-root; empty = the dataset file's folder
  std::filesystem::path clouds;  // --cloud-root; empty = `images`
};

// The file a stored path stands for: absolute paths as they are, relative ones under the root.
std::filesystem::path image_path(const std::filesystem::path& dataset_file, const std::string& file,
                                 const MediaRoots& roots = {});
std::filesystem::path cloud_path(const std::filesystem::path& dataset_file, const std::string& file,
                                 const MediaRoots& roots = {});

// For the commands that need the pixels: an error (field image.file / cloud.file, no file or
// line: the caller places it) when the record's image (cloud) is not a file where it resolves.
Status check_image_file(const std::filesystem::path& dataset_file, const Record& record, const MediaRoots& roots);
Status check_cloud_file(const std::filesystem::path& dataset_file, const Record& record, const MediaRoots& roots);

// `path` as the system resolves it when it is opened: absolute, symlinks followed (as far as the
// path exists), no "." or ".." (a ".." after a symlinked folder climbs the real folder's parents,
// which lexically_normal gets wrong). For comparing, keying and relating paths.
std::filesystem::path real_path(const std::filesystem::path& path);

// A relative path from `folder` to `target` (both real_path), '/'-separated; the absolute target
// when there is no relative path (another root).
std::string path_from(const std::filesystem::path& folder, const std::filesystem::path& target);

// A path stored relative to `from_file`'s folder, rewritten to reach the same file from
// `to_file`'s folder (path_from); absolute paths, and an empty `from_file` or `to_file`, leave it
// as it is. rebase_record_paths does it for a record's image and cloud: what merge, filter and the
// format converters do to the records they write elsewhere.
std::string rebase_path(const std::filesystem::path& from_file, const std::filesystem::path& to_file, const std::string& path);
void rebase_record_paths(Record& record, const std::filesystem::path& from_file, const std::filesystem::path& to_file);

struct RelocateOptions {
  std::filesystem::path input;   // the dataset where it is now
  std::filesystem::path output;  // the dataset written for its new place (atomically)
  MediaRoots roots;              // where the files are now, when not where `input`'s paths say
};

// Writes `input`'s records to `output` with every relative image and cloud path rewritten to
// reach the same file from `output`'s folder (absolute paths stay). Each record's files must
// exist; errors are located by line, and nothing is written when there is one.
std::vector<Error> relocate_dataset(const RelocateOptions& options, std::size_t* count = nullptr);

}  // namespace imdial
