// Label Studio's image references as task.data holds them: uploads (/data/upload/3/1f2e3d4c-x.png),
// local files (/data/local-files/?d=imdial/x.png), buckets (s3://, gs://, azure-blob://), URLs and
// plain paths (converters/LABELSTUDIO.md, "Image references"). Ingest resolves them under
// --images; a dataset ingested with --no-images keeps them as image.file, and every command that
// opens images resolves them the same way under --image-root (media_paths.h).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace imdial {

// Where a reference points under `images_dir`: the candidate paths in the order tried (a
// reference never leaves the folder).
std::vector<std::filesystem::path> labelstudio_image_candidates(std::string_view reference, const std::filesystem::path& images_dir);
// The local file name a reference stands for (upload prefix stripped, ?d= decoded).
std::string labelstudio_local_name(std::string_view reference);
// True for an upload, local-files, bucket or URL reference (not a plain path).
bool is_labelstudio_reference(std::string_view reference);
std::string url_decode(std::string_view text);

}  // namespace imdial
