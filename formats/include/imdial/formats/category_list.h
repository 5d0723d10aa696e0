// A list of canonical category names with their synonyms (data/categories.txt): what
// `ingest --categories` maps free-text categories to and what `validate --categories` checks
// against. One name per line, synonyms after a colon, comma-separated; '#' starts a comment:
//   coke can: can of coke, coca-cola can
// Names compare as normalise_words makes them (case, punctuation and spacing do not count), and a
// plural last word stands for its singular ("Coke cans " is "coke can").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "imdial/formats/error.h"

namespace imdial {

class CategoryList {
 public:
  // Errors name the file and line: an empty name or synonym, a name or synonym that stands for two
  // canonical names.
  static Result<CategoryList> parse(std::string_view text, std::string_view file);
  static Result<CategoryList> load(const std::filesystem::path& file);

  // The canonical name `written` stands for, as the list writes it; nullopt when it is none.
  std::optional<std::string> canonical(std::string_view written) const;
  const std::vector<std::string>& names() const { return names_; }
  const std::string& file() const { return file_; }

 private:
  std::vector<std::string> names_;
  std::unordered_map<std::string, std::size_t> index_;  // normalised name or synonym -> names_
  std::string file_;
};

}  // namespace imdial
