// The word lists behind the language rules (data/words/, documented in data/words/README.md):
// yes-like and no-like answer openings, and groups of names for one object category.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/text.h"

namespace imdial::validators {

// normalise_words and plural_forms are formats/text.h's (the category lists use them too).
using ::imdial::normalise_words;
using ::imdial::plural_forms;
using ::imdial::singular_forms;

enum class Polarity { kNone, kYes, kNo };
std::string_view to_string(Polarity polarity);

class Lexicon {
 public:
  // From lists in memory (tests); entries are normalised here.
  Lexicon(std::vector<std::string> yes, std::vector<std::string> no,
          std::vector<std::vector<std::string>> synonym_groups);
  Lexicon() = default;

  // Polarity of an answer: the longest yes or no phrase that the normalised answer equals or
  // starts with (followed by a space).
  Polarity polarity(std::string_view answer) const;

  // Every normalised form (singular and plural, of every name in the category's synonym group)
  // that names `category`. Empty for an empty category.
  std::vector<std::string> category_terms(std::string_view category) const;

  // The first term of category_terms(category) found as whole words in `normalised_text`
  // (the output of normalise_words), or empty.
  std::string find_category_name(std::string_view normalised_text, std::string_view category) const;

 private:
  std::vector<std::string> yes_, no_;
  std::vector<std::vector<std::string>> groups_;
  std::unordered_map<std::string, std::size_t> group_of_;  // normalised name (and singular) -> group
  mutable std::unordered_map<std::string, std::vector<std::string>> terms_cache_;
};

// Reads DATA_DIR/words/{yes,no,category_synonyms}.txt. Errors name the file (and line).
Result<Lexicon> load_lexicon(const std::filesystem::path& data_dir);

}  // namespace imdial::validators
