#include "imdial/validators/lexicon.h"

#include <algorithm>
#include <sstream>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"

namespace imdial::validators {
namespace {

// Replaces the last word of a phrase.
std::string with_last_word(std::string_view phrase, std::string_view word) {
  auto sp = phrase.rfind(' ');
  if (sp == std::string_view::npos) return std::string(word);
  return std::string(phrase.substr(0, sp + 1)) + std::string(word);
}

std::string_view last_word(std::string_view phrase) {
  auto sp = phrase.rfind(' ');
  return sp == std::string_view::npos ? phrase : phrase.substr(sp + 1);
}

// Whole-word containment: `needle` (normalised) in `hay` (normalised).
bool contains_words(std::string_view hay, std::string_view needle) {
  if (needle.empty()) return false;
  std::size_t pos = 0;
  while ((pos = hay.find(needle, pos)) != std::string_view::npos) {
    const bool left = pos == 0 || hay[pos - 1] == ' ';
    const std::size_t end = pos + needle.size();
    const bool right = end == hay.size() || hay[end] == ' ';
    if (left && right) return true;
    ++pos;
  }
  return false;
}

bool starts_with_words(std::string_view text, std::string_view phrase) {
  if (phrase.empty() || text.size() < phrase.size() || text.substr(0, phrase.size()) != phrase) return false;
  return text.size() == phrase.size() || text[phrase.size()] == ' ';
}

// Non-comment, non-blank lines of a list file, with their line numbers.
Result<std::vector<std::pair<std::int64_t, std::string>>> read_list(const std::filesystem::path& path) {
  auto text = read_input(path, "a word list");
  if (!text) return text.error();
  std::vector<std::pair<std::int64_t, std::string>> out;
  std::istringstream in(*text);
  std::string line;
  std::int64_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    out.emplace_back(n, line);
  }
  return out;
}

}  // namespace

std::string_view to_string(Polarity p) {
  switch (p) {
    case Polarity::kYes: return "yes";
    case Polarity::kNo: return "no";
    case Polarity::kNone: break;
  }
  return "none";
}

Lexicon::Lexicon(std::vector<std::string> yes, std::vector<std::string> no,
                 std::vector<std::vector<std::string>> synonym_groups) {
  for (auto& p : yes)
    if (auto n = normalise_words(p); !n.empty()) yes_.push_back(std::move(n));
  for (auto& p : no)
    if (auto n = normalise_words(p); !n.empty()) no_.push_back(std::move(n));
  for (auto& group : synonym_groups) {
    std::vector<std::string> names;
    for (auto& name : group)
      if (auto n = normalise_words(name); !n.empty()) names.push_back(std::move(n));
    if (names.empty()) continue;
    const std::size_t g = groups_.size();
    for (const auto& n : names) {
      group_of_.emplace(n, g);  // first group wins when a name is in two
      for (const auto& s : singular_forms(last_word(n))) group_of_.emplace(with_last_word(n, s), g);
    }
    groups_.push_back(std::move(names));
  }
}

Polarity Lexicon::polarity(std::string_view answer) const {
  const std::string a = normalise_words(answer);
  std::size_t best_yes = 0, best_no = 0;
  for (const auto& p : yes_)
    if (p.size() > best_yes && starts_with_words(a, p)) best_yes = p.size();
  for (const auto& p : no_)
    if (p.size() > best_no && starts_with_words(a, p)) best_no = p.size();
  if (best_yes == 0 && best_no == 0) return Polarity::kNone;
  return best_yes >= best_no ? Polarity::kYes : Polarity::kNo;
}

std::vector<std::string> Lexicon::category_terms(std::string_view category) const {
  const std::string key = normalise_words(category);
  if (key.empty()) return {};
  if (auto it = terms_cache_.find(key); it != terms_cache_.end()) return it->second;
  std::vector<std::string> names{key};
  auto g = group_of_.find(key);
  for (const auto& s : singular_forms(last_word(key))) {  // a plural category name ("mugs")
    if (g != group_of_.end()) break;
    g = group_of_.find(with_last_word(key, s));
  }
  if (g != group_of_.end()) names.insert(names.end(), groups_[g->second].begin(), groups_[g->second].end());
  std::vector<std::string> terms;
  for (const auto& n : names) {
    terms.push_back(n);
    for (const auto& p : plural_forms(last_word(n))) terms.push_back(with_last_word(n, p));
    for (const auto& s : singular_forms(last_word(n))) terms.push_back(with_last_word(n, s));
  }
  // Longest first, so a message quotes "water bottle" rather than "bottle"; no duplicates.
  std::stable_sort(terms.begin(), terms.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  std::vector<std::string> unique;
  for (auto& t : terms)
    if (std::find(unique.begin(), unique.end(), t) == unique.end()) unique.push_back(std::move(t));
  terms_cache_.emplace(key, unique);
  return unique;
}

std::string Lexicon::find_category_name(std::string_view normalised_text, std::string_view category) const {
  for (const auto& t : category_terms(category))
    if (contains_words(normalised_text, t)) return t;
  return {};
}

Result<Lexicon> load_lexicon(const std::filesystem::path& data_dir) {
  const std::filesystem::path words = data_dir / "words";
  std::vector<std::string> yes, no;
  std::vector<std::vector<std::string>> groups;
  for (auto [name, out] : {std::pair{"yes.txt", &yes}, std::pair{"no.txt", &no}}) {
    auto lines = read_list(words / name);
    if (!lines) return lines.error();
    for (auto& [n, l] : *lines) out->push_back(l);
  }
  const auto syn_path = words / "category_synonyms.txt";
  auto lines = read_list(syn_path);
  if (!lines) return lines.error();
  for (auto& [n, l] : *lines) {
    std::vector<std::string> group;
    std::size_t start = 0;
    while (start <= l.size()) {
      auto comma = l.find(',', start);
      if (comma == std::string::npos) comma = l.size();
      std::string name = l.substr(start, comma - start);
      if (normalise_words(name).empty()) {
        Error e = make_error("empty name in a synonym group (two commas, or a trailing comma)");
        e.file = syn_path.string();
        e.line = n;
        return e;
      }
      group.push_back(std::move(name));
      start = comma + 1;
    }
    groups.push_back(std::move(group));
  }
  return Lexicon(std::move(yes), std::move(no), std::move(groups));
}

}  // namespace imdial::validators
