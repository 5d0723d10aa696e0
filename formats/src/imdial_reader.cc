#include "imdial/formats/imdial_reader.h"

namespace imdial {

Status ImdialReader::open(const std::filesystem::path& file, std::ifstream& in) {
  auto fail = [&](std::string message) {
    Error e = make_error(std::move(message));
    e.file = file.string();
    return e;
  };
  std::error_code ec;
  // Checked first: a folder opens as a stream on Linux and fails only when read.
  if (std::filesystem::is_directory(file, ec)) return fail("is a folder, not an IM-Dial file");
  in.open(file, std::ios::binary);
  if (in) return {};
  if (!std::filesystem::exists(file, ec) && !ec) return fail("no such file");
  return fail("cannot open file");
}

Error ImdialReader::located(Error e, std::string_view name, std::int64_t line) const {
  e.file = std::string(name);
  e.line = line;
  return e;
}

Error ImdialReader::duplicate_id(std::string_view id, std::string_view name, std::int64_t line) const {
  return located(make_error("duplicate record id '" + std::string(id) + "'", "id"), name, line);
}

bool ImdialReader::SeenIds::insert(std::string_view id) {
  spans_.emplace_back(arena_.size(), id.size());
  arena_.append(id);
  auto ids = [this](std::size_t i) { return std::string_view(arena_).substr(spans_[i].first, spans_[i].second); };
  if (index_.insert(ids, spans_.size() - 1)) return true;
  arena_.resize(spans_.back().first);
  spans_.pop_back();
  return false;
}

}  // namespace imdial
