// Which records a command works on: `--where EXPR` (a small expression over record fields) and
// `--ids FILE` (a list of ids). `imdial filter`, `stats`, `validate` and `eval` take both; the
// language is documented in validators/README.md "Selecting records".
//
//   expr     := term ('or' term)*            term := factor ('and' factor)*
//   factor   := 'not' factor | '(' expr ')' | test
//   test     := FIELD OP VALUE | 'has_cloud'
//   FIELD    := split | id | image | category | target.category | regions | candidates | rounds
//             | utterance | question | answer | finding
//   OP       := == | != | < | <= | > | >= | contains | matches
//   VALUE    := a word (letters, digits, - _ . * ? [ ] /), a "quoted string" or a number
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/record.h"

namespace imdial::validators {

class RecordFilter {
 public:
  // Errors name the option and the position: "--where: 1:14: unknown field 'catgory', did you
  // mean 'category'?" (field "--where", message from "1:14").
  static Result<RecordFilter> parse(std::string_view expression, std::string_view option = "--where");

  // True when the expression tests validator findings: the caller then validates the dataset and
  // passes each record's finding rule ids to matches().
  bool needs_findings() const { return needs_findings_; }
  bool matches(const Record& record, std::span<const std::string> findings = {}) const;
  const std::string& text() const { return text_; }

  struct Node;  // the parsed expression (src/select.cc)

 private:
  std::shared_ptr<const Node> root_;
  std::string text_;
  bool needs_findings_ = false;
};

// The ids of an --ids file, each with the line it is first on: one per line, blank lines and '#'
// comments skipped. An empty list is an error ("FILE: no ids").
Result<std::map<std::string, std::int64_t>> read_id_list(const std::filesystem::path& file);

// --where and --ids together, as every command applies them: a record is selected when it
// matches the filter (if any) and its id is listed (if a list is given).
struct Selection {
  std::optional<RecordFilter> where;
  std::optional<std::map<std::string, std::int64_t>> ids;  // id -> its line in ids_file
  std::filesystem::path ids_file;
  bool active() const { return where || ids; }
  bool needs_findings() const { return where && where->needs_findings(); }
  bool selects(const Record& record, std::span<const std::string> findings = {}) const;
};
// Parses --where (when not empty) and reads --ids (when not empty).
Result<Selection> make_selection(const std::string& where, const std::filesystem::path& ids_file);

// The rule ids of the findings of each record of `records` (validated together, as `imdial
// validate` would: every rule that needs no images), by position. For a filter on findings.
Result<std::vector<std::vector<std::string>>> findings_by_record(const std::vector<Record>& records,
                                                                 const std::filesystem::path& dataset_file,
                                                                 const std::filesystem::path& data_dir);

// The positions of `records` the selection keeps, in order; the ids of --ids that no record has are
// an error naming the first (and how many). Findings are computed when the filter needs them (as
// `imdial validate` without options would), unless `findings` (by position) are given: validate
// passes those of its own run, with its options.
Result<std::vector<std::size_t>> select_records(const Selection& selection, const std::vector<Record>& records,
                                                const std::filesystem::path& dataset_file,
                                                const std::filesystem::path& data_dir,
                                                const std::vector<std::vector<std::string>>* findings = nullptr);

}  // namespace imdial::validators
