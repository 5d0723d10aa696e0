#include "imdial/formats/category_list.h"

#include "imdial/formats/input_file.h"
#include "imdial/formats/text.h"

namespace imdial {
namespace {

// The key of a name, and of its last word's singular guesses ("coke cans" -> "coke can").
std::vector<std::string> keys_of(std::string_view written) {
  const std::string n = normalise_words(written);
  std::vector<std::string> out{n};
  const auto sp = n.rfind(' ');
  const std::string head = sp == std::string::npos ? "" : n.substr(0, sp + 1);
  for (const std::string& s : singular_forms(sp == std::string::npos ? n : n.substr(sp + 1))) out.push_back(head + s);
  return out;
}

std::string trimmed(std::string_view s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string_view::npos) return {};
  const auto b = s.find_last_not_of(" \t\r");
  return std::string(s.substr(a, b - a + 1));
}

}  // namespace

Result<CategoryList> CategoryList::parse(std::string_view text, std::string_view file) {
  CategoryList list;
  list.file_ = std::string(file);
  std::unordered_map<std::string, std::size_t> written;  // the names and synonyms as written
  std::vector<std::vector<std::string>> terms_of;        // per name: itself and its synonyms
  std::int64_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    if (trimmed(line).empty()) continue;
    const auto colon = line.find(':');
    const std::string name = trimmed(line.substr(0, colon));
    auto fail = [&](const std::string& message) { return at_line(make_error(message), file, line_number); };
    if (normalise_words(name).empty()) return fail("a line without a category name");
    std::vector<std::string> terms{name};
    if (colon != std::string_view::npos) {
      std::string_view rest = line.substr(colon + 1);
      std::size_t p = 0;
      while (p <= rest.size()) {
        std::size_t comma = rest.find(',', p);
        if (comma == std::string_view::npos) comma = rest.size();
        const std::string synonym = trimmed(rest.substr(p, comma - p));
        if (normalise_words(synonym).empty()) return fail("an empty synonym of '" + name + "'");
        terms.push_back(synonym);
        p = comma + 1;
      }
    }
    const std::size_t id = list.names_.size();
    list.names_.push_back(name);
    for (const std::string& t : terms) {
      const std::string key = normalise_words(t);
      auto [it, added] = written.emplace(key, id);
      if (!added && it->second != id)
        return fail("'" + t + "' already stands for '" + list.names_[it->second] + "'");
    }
    terms_of.push_back(std::move(terms));
  }
  // The written forms first, every line's: a plural or singular guess never takes a key a name
  // or synonym has, whichever line comes first ("glass" and "glasses" may both be names).
  list.index_ = written;
  for (std::size_t id = 0; id < terms_of.size(); ++id) {
    for (const std::string& t : terms_of[id]) {
      // Plurals of the list's names ("glasses"), and singular guesses for plural names.
      const std::string n = normalise_words(t);
      const auto sp = n.rfind(' ');
      const std::string head = sp == std::string::npos ? "" : n.substr(0, sp + 1);
      for (const std::string& p : plural_forms(sp == std::string::npos ? n : n.substr(sp + 1))) list.index_.emplace(head + p, id);
      for (const std::string& k : keys_of(t)) list.index_.emplace(k, id);
    }
  }
  if (list.names_.empty()) return file_error(file, "no categories");
  return list;
}

Result<CategoryList> CategoryList::load(const std::filesystem::path& file) {
  auto text = read_input(file, "a category list");
  if (!text) return text.error();
  return parse(without_bom(*text), file.string());
}

std::optional<std::string> CategoryList::canonical(std::string_view written) const {
  for (const std::string& k : keys_of(written))
    if (auto it = index_.find(k); it != index_.end()) return names_[it->second];
  return std::nullopt;
}

}  // namespace imdial
