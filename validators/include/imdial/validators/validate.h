// `imdial validate`: every rule of the catalogue (rules.h) over a dataset, all findings
// collected (never stopping at the first). Exit: 0 clean, 1 errors (or warnings with strict),
// 2 when an input file cannot be read. Lines that are not valid IM-Dial become `schema`
// findings, so a broken record is reported beside the other rules' findings (RULES.md).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "imdial/formats/category_list.h"
#include "imdial/formats/error.h"
#include "imdial/formats/media_paths.h"
#include "imdial/validators/dataset.h"
#include "imdial/validators/lexicon.h"
#include "imdial/validators/rules.h"
#include "imdial/validators/select.h"

namespace imdial::validators {

struct ValidateOptions {
  std::vector<std::filesystem::path> inputs;  // validated together (cross-split rules, ids)
  bool images = false;                        // run the rules that open image files
  MediaRoots roots;                           // --image-root: where relative image paths resolve
  bool strict = false;                        // warnings count towards exit 1
  std::vector<std::string> only;              // rule ids; empty = all
  std::vector<std::string> skip;              // rule ids
  std::filesystem::path data_dir;             // holds words/ (yes/no lists, category synonyms)
  // --where / --ids: every rule runs on the whole dataset (duplicate ids, split leaks need all of
  // it), and the findings of the selected records are reported (plus lines that did not parse).
  Selection selection;
  // --categories FILE: the rule category-not-in-list checks every region's category against it
  // (formats/category_list.h); without one the rule has nothing to check.
  std::filesystem::path categories_file;
  std::shared_ptr<const CategoryList> categories;  // loaded from categories_file by validate()

  double min_box_side = 4;         // box-too-small: pixels, in width and in height
  double duplicate_iou = 0.95;     // duplicate-region: IoU above this in one candidate set
  double polarity_iou = 0.5;       // answer-polarity: r^q counts as the target at IoU >= this
  double reachable_iou = 0.5;      // target-unreachable: a candidate hits r* at this IoU
  int phash_max_distance = 4;      // split-near-duplicate: pHash Hamming distance (of 64 bits)

  Status check() const;
};

struct ValidationReport {
  std::vector<std::filesystem::path> files;
  std::size_t records = 0;     // records parsed (selected, with --where / --ids)
  std::size_t unparsed = 0;    // lines that did not parse (schema findings when enabled)
  std::size_t rules_run = 0;
  std::vector<Finding> findings;  // in file and line order, catalogue order within a record
  std::size_t errors = 0;
  std::size_t warnings = 0;

  // kFindings when there are errors, or warnings and `strict`.
  ExitCode exit_code(bool strict) const;
};

// Loads the lexicon and the inputs (ReadOptions without reference and id checks, so those are
// findings), then validates. Error = an input or the lexicon cannot be read (exit 2).
Result<ValidationReport> validate(const ValidateOptions& options);
// The same on a dataset already in memory (`options.inputs` is not read): the rule selection and
// the lexicon come from `options`. Error = a bad rule selection or an unreadable lexicon.
Result<ValidationReport> validate_loaded(const Dataset& dataset, const ValidateOptions& options);
// Records in memory, validated as if `file` held them in this order (record i at line i + 1): how
// merge and filter check what they write, what a --where on findings asks, and the Python module's
// validate(records).
Result<ValidationReport> validate_records(const std::vector<Record>& records, const std::filesystem::path& file,
                                          const ValidateOptions& options);

// The core, on a dataset in memory. `dataset.read_errors` become `schema` findings.
ValidationReport validate_dataset(const Dataset& dataset, const Lexicon& lexicon, const ValidateOptions& options,
                                  const RuleSelection& selection);

// Text: one line per finding (Finding::str) and a summary line. JSON: one object
// {files, records, unparsed, rules, errors, warnings, findings: [{rule, severity, file, line,
// record, field, message, hint}]}.
std::string format_report_text(const ValidationReport& report);
std::string format_report_json(const ValidationReport& report);

}  // namespace imdial::validators
