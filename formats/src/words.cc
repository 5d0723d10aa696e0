// Words as the language rules and the category lists compare them (text.h).
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/text.h"

namespace imdial {
namespace {

bool is_word_byte(unsigned char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c >= 0x80;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

bool is_vowel(char c) { return c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u'; }

}  // namespace

// Singular guesses of a word that may be plural ("boxes" -> "box", "boxe"; "batteries" -> "battery").
// Wrong guesses ("boxe") are harmless: they only have to not be other words.
std::vector<std::string> singular_forms(std::string_view w) {
  std::vector<std::string> out;
  if (w.size() > 3 && ends_with(w, "ies")) out.push_back(std::string(w.substr(0, w.size() - 3)) + "y");
  if (w.size() > 3 && ends_with(w, "ves")) {
    out.push_back(std::string(w.substr(0, w.size() - 3)) + "f");
    out.push_back(std::string(w.substr(0, w.size() - 3)) + "fe");
  }
  if (w.size() > 3 && ends_with(w, "es") && !ends_with(w, "sses")) {
    // Only where the plural took "es": boxes, dishes, peaches (not "glasses" -> "glass").
    const std::string_view stem = w.substr(0, w.size() - 2);
    if (ends_with(stem, "s") || ends_with(stem, "x") || ends_with(stem, "z") || ends_with(stem, "ch") ||
        ends_with(stem, "sh"))
      out.push_back(std::string(stem));
  }
  if (w.size() > 1 && ends_with(w, "s") && !ends_with(w, "ss")) out.push_back(std::string(w.substr(0, w.size() - 1)));
  return out;
}

std::string normalise_words(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  bool space = true;  // suppress leading spaces
  for (unsigned char c : text) {
    if (is_word_byte(c)) {
      out.push_back(c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : static_cast<char>(c));
      space = false;
    } else if (!space) {
      out.push_back(' ');
      space = true;
    }
  }
  if (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::vector<std::string> plural_forms(std::string_view w) {
  std::vector<std::string> out;
  if (w.empty()) return out;
  const std::string s(w);
  if (ends_with(w, "s") || ends_with(w, "x") || ends_with(w, "z") || ends_with(w, "ch") || ends_with(w, "sh")) {
    out.push_back(s + "es");
  } else if (w.size() > 1 && w.back() == 'y' && !is_vowel(w[w.size() - 2])) {
    out.push_back(s.substr(0, s.size() - 1) + "ies");
  } else if (ends_with(w, "fe")) {
    out.push_back(s.substr(0, s.size() - 2) + "ves");
    out.push_back(s + "s");
  } else if (w.back() == 'f') {
    out.push_back(s.substr(0, s.size() - 1) + "ves");
    out.push_back(s + "s");
  } else {
    out.push_back(s + "s");
  }
  return out;
}

}  // namespace imdial
