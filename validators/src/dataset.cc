#include "imdial/validators/dataset.h"

#include <string_view>
#include <unordered_map>

#include "imdial/formats/imdial_reader.h"
#include "imdial/formats/input_file.h"
#include "imdial/validators/lexicon.h"

namespace imdial::validators {

void Dataset::add(const std::filesystem::path& file, LoadedDataset loaded) {
  const auto index = static_cast<std::uint32_t>(files.size());
  files.push_back(file);
  records.reserve(records.size() + loaded.records.size());
  where.reserve(where.size() + loaded.records.size());
  for (std::size_t i = 0; i < loaded.records.size(); ++i) {
    records.push_back(std::move(loaded.records[i]));
    where.push_back({index, i < loaded.lines.size() ? loaded.lines[i] : 0});
  }
  for (auto& e : loaded.errors) read_errors.push_back(std::move(e));
}

Result<Dataset> load_dataset(const std::vector<std::filesystem::path>& files, const ReadOptions& options) {
  Dataset d;
  for (std::size_t f = 0; f < files.size(); ++f)
    for (std::size_t g = 0; g < f; ++g)
      if (same_file(files[f], files[g]))
        return file_error(files[f].string(), "is given twice" + (files[f] == files[g] ? std::string() : " (also as " + files[g].string() + ")"));
  for (const auto& path : files) {
    const auto index = static_cast<std::uint32_t>(d.files.size());
    d.files.push_back(path);
    ImdialReader reader(options);
    const Status read = reader.read(path, [&](Record&& r, std::int64_t line) {
      d.records.push_back(std::move(r));
      d.where.push_back({index, line});
    });
    if (!read) return read.error();
    for (Error& e : reader.take_errors()) d.read_errors.push_back(std::move(e));
  }
  // Ids are unique across the files too (each file's reader checks its own): counted twice, a
  // record would weigh twice in every figure.
  if (options.check_unique_ids && files.size() > 1) {
    std::unordered_map<std::string_view, std::size_t> first;
    for (std::size_t i = 0; i < d.records.size(); ++i) {
      auto [it, added] = first.emplace(d.records[i].id, i);
      if (added || d.where[i].file == d.where[it->second].file) continue;
      const auto& was = d.where[it->second];
      d.read_errors.push_back(at_line(make_error("record '" + d.records[i].id + "' is also " + d.files[was.file].string() + ":" +
                                                     std::to_string(was.line),
                                                 "id"),
                                      d.file_of(i).string(), d.where[i].line));
    }
  }
  return d;
}

std::string image_key(const Record& record, const std::filesystem::path& dataset_file, const MediaRoots& roots) {
  if (!record.image.sha256.empty()) return "sha256:" + record.image.sha256;
  return "file:" + real_path(image_path(dataset_file, record.image.file, roots)).string();
}

std::string category_key(const std::string& category) { return normalise_words(category); }

}  // namespace imdial::validators
