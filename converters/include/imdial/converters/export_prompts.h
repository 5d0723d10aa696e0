// The prompt set of the training exporter: the encoder texts of VG, Q-gen and A-int as data
// (data/prompts/reference.json), and the one text normaliser (OFA's pre_caption as the reference
// uses it). Nothing here holds wording: every string comes from the prompt file, so a user can change
// the prompts without rebuilding. File layout and the reference's choices: converters/EXPORT.md.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "imdial/formats/error.h"

namespace imdial::converters {

// The normalisation rules, applied in this order (OFA's pre_caption):
//   lower-case (ASCII letters only; Python's str.lower also folds non-ASCII letters), strip the
//   leading characters in `strip_leading`, each `replace` pair in order (all occurrences),
//   runs of two or more whitespace characters -> one space (Python's re \s{2,}, ASCII whitespace),
//   trim (a trailing '\n' run, then spaces at both ends), keep the first `max_words` words of a
//   split on single spaces (0 = no limit).
struct PromptNormalisation {
  bool lower_case = false;
  std::string strip_leading;
  std::vector<std::pair<std::string, std::string>> replace;
  bool collapse_whitespace = false;
  bool trim = false;
  int max_words = 0;
};

// The one normaliser of prompt texts.
std::string normalise_prompt_text(std::string_view text, const PromptNormalisation& rules);

struct PromptTemplate {
  std::string text;        // with named placeholders, e.g. "{dialogue}"
  bool normalise = false;  // normalise the text filled into the placeholder
};

struct PromptSet {
  std::string name;
  // Pieces of a dialogue history, each with one "{text}".
  std::string instruction;
  std::string question;
  std::string answer;
  PromptTemplate vg;    // "{dialogue}"
  PromptTemplate qgen;  // "{history}" and "{region}"
  PromptTemplate aint;  // "{question}" and "{region}"
  PromptNormalisation normalisation;
};

// Strict: every key is required, unknown keys and templates without their placeholders are
// errors naming the file and the field.
Result<PromptSet> parse_prompt_set(std::string_view json, std::string_view file_name);
Result<PromptSet> load_prompt_set(const std::filesystem::path& path);
// The file of a prompt set as `--prompts` names it: "reference" is the installed
// data/prompts/reference.json (formats/install_layout.h), anything else a path.
std::filesystem::path prompt_set_file(std::string_view name_or_path);

// `texts` = [utterance, q1, a1, q2, a2, ...] -> instruction piece, then a question piece and an
// answer piece per round (a trailing question without answer gets its question piece only).
std::string compose_history(const PromptSet& prompts, std::span<const std::string> texts);

// Replaces every "{name}" in `tmpl` by `value`.
std::string fill_placeholder(std::string_view tmpl, std::string_view name, std::string_view value);

// The encoder texts. Each normalises the filled-in text when its template says so.
std::string vg_source(const PromptSet& prompts, std::span<const std::string> history_texts);
std::string qgen_source(const PromptSet& prompts, std::span<const std::string> history_texts,
                        std::string_view region_tokens);
std::string aint_source(const PromptSet& prompts, std::string_view question, std::string_view region_tokens);

}  // namespace imdial::converters
