#include "imdial/formats/imdial_reader.h"

#include "imdial/formats/input_file.h"

namespace imdial {

Status ImdialReader::open(const std::filesystem::path& file, std::ifstream& in) {
  return open_input(file, "an IM-Dial file", in);
}

Error ImdialReader::duplicate_id(std::string_view id, std::string_view name, std::int64_t line) const {
  return at_line(make_error("duplicate record id '" + std::string(id) + "'", "id"), name, line);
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
