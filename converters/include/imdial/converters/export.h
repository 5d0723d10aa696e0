// Training sequences for the three PROGrasp modules (VG, Q-gen, A-int) and the evaluation file,
// written as OFA TSV (the reference layouts, column for column) or as JSON Lines for other
// trainers. One streaming pass over an IM-Dial file writes every selected module together, so
// each image is read once per run (within a bounded cache) and memory does not grow with the
// number of dialogues. Layouts, the reference's quirks and every difference: converters/EXPORT.md.
//
// Per record (R_n = candidates after round n, r^q_n = rounds[n-1].ask, r* = target):
//   VG    round n = 0..N: source = VG prompt over D_<=n, target = R_n sorted by x1, 4 tokens a box
//   Q-gen round n = 1..N: source = Q-gen prompt over D_<=n-1 + tokens of r^q_n, target = q_n
//   A-int round n = 1..N: source = A-int prompt over q_n + tokens of r*, target = a_n
//   eval  val: VG prompt over D_<=N, r*; test splits: VG prompt over the utterance, R_0
// Training modules take the train, val and unassigned splits; eval takes val and the test splits.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/converters/export_prompts.h"
#include "imdial/formats/error.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/quantize.h"
#include "imdial/formats/record.h"

namespace imdial::converters {

enum class ExportModule { kVg, kQgen, kAint, kEval };
inline constexpr std::array<ExportModule, 4> kAllExportModules = {ExportModule::kVg, ExportModule::kQgen,
                                                                  ExportModule::kAint, ExportModule::kEval};
std::string_view to_string(ExportModule module);  // "vg", "qgen", "aint", "eval"
// "vg" | "qgen" | "aint" | "eval" | "all"
Result<std::vector<ExportModule>> parse_export_modules(std::string_view text);
// The reference file name part: "vg", "questioner", "answerer", "common".
std::string_view reference_file_part(ExportModule module);

enum class ExportFormat { kOfaTsv, kJsonl };
Result<ExportFormat> parse_export_format(std::string_view text);  // "ofa-tsv" | "jsonl"
std::string_view to_string(ExportFormat format);

enum class ExportCompat { kNone, kReference };
Result<ExportCompat> parse_export_compat(std::string_view text);  // "none" | "reference"

// "train", "val", "test_seen", "test_unseen", "test_cluttered", "unassigned" (file names).
std::string split_file_stem(Split split);

struct ExportOptions {
  std::filesystem::path dataset;     // IM-Dial file
  std::filesystem::path output_dir;  // created when missing
  MediaRoots roots;                  // --image-root: where relative image paths resolve
  std::vector<ExportModule> modules{kAllExportModules.begin(), kAllExportModules.end()};
  ExportFormat format = ExportFormat::kOfaTsv;
  int bins = 1000;
  // Unset: round, except floor for VG under --compat reference. Set: every module.
  std::optional<QuantMode> quant;
  ExportCompat compat = ExportCompat::kNone;
  std::filesystem::path prompts;  // prompt set file (the CLI resolves "reference")
  std::size_t shard_size = 0;     // rows per file; 0 = one file per split and module
  std::size_t image_cache_bytes = std::size_t{256} << 20;
  // A region box reaching outside its image is an error naming the record and field (its bins
  // would be clamped, silently moving the box); with `clip` it is clipped to the image and counted.
  // An inverted box is always an error.
  bool clip = false;
  Status check() const;
};

// How the example builder works; derived from ExportOptions by export_dataset.
struct ExampleSettings {
  PromptSet prompts;
  Quantizer vg_quant;    // VG targets
  Quantizer qa_quant;    // Q-gen / A-int region tokens and eval targets
  bool compat_reference = false;
  // Default mode: tabs and line breaks in texts -> spaces, '/' in history texts -> spaces.
  bool repair_texts = true;
};

// Counts of what the builder repaired or could not export.
struct ExampleCounts {
  std::size_t row_breaks_replaced = 0;     // tabs, '\r', '\n' in texts
  std::size_t slashes_replaced = 0;        // '/' in history texts
  std::size_t empty_candidate_sets = 0;    // VG rounds without candidates: not exported
  std::size_t over_five_boxes = 0;         // VG targets longer than the 20-token generation limit
  std::size_t rounds_beyond_first = 0;     // --compat reference: rounds 2..N not exported
  std::size_t no_question_region = 0;      // --compat reference: no first candidate to ask about
  std::size_t boxes_clipped = 0;           // --clip: region boxes reaching outside their image, clipped to it
};

// One example, in both renderings.
struct ExportExample {
  ExportModule module = ExportModule::kVg;
  int round = 0;
  std::int64_t index = 0;  // the record's position in its split (the idx column)
  std::string source;  // encoder text
  std::string target;  // decoder text
  std::vector<Box> boxes;                // pixels: the target boxes (VG, eval) or the prompt's region
  std::vector<std::array<int, 4>> bins;  // `boxes` quantised with `quant`
  Quantizer quant;
  // The ofa-tsv columns before the image column, unquoted.
  std::array<std::string, 4> columns;
};

// The examples of one record for one module, appended to `out`. `index` is the record's position
// among the records of its split (the reference's idx column). Records of splits the module does
// not take give none. Omissions are counted in `counts`; text repairs are not (a record's texts
// serve several modules): count_text_repairs counts them once per record.
void build_examples(const Record& record, std::int64_t index, ExportModule module, const ExampleSettings& settings,
                    ExampleCounts& counts, std::vector<ExportExample>& out);

void count_text_repairs(const Record& record, const ExampleSettings& settings, ExampleCounts& counts);

// The settings export_dataset uses for `options` with its prompt set already read: one place for
// the defaults (floor for VG under --compat reference, round otherwise).
ExampleSettings example_settings(const ExportOptions& options, PromptSet prompts);

// The idx column: each record's position among the records of its split, in reading order.
class SplitIndex {
 public:
  std::int64_t next(Split split) { return next_[split]++; }

 private:
  std::map<Split, std::int64_t> next_;
};

// Every example export writes for one record (`index` from SplitIndex), each module of `modules`
// in turn, appended to `out`; counts the text repairs once and the (record, module) pairs whose
// split a module does not take. False when no module takes the record. export_dataset and the
// Python module's training_examples both build their rows here.
bool build_record_examples(const Record& record, std::int64_t index, std::span<const ExportModule> modules,
                           const ExampleSettings& settings, ExampleCounts& counts, std::size_t& skipped_by_split,
                           std::vector<ExportExample>& out);

// One ofa-tsv row with its line end ("\r\n" and csv quoting under compat, "\n" otherwise).
void append_tsv_row(std::string& out, const ExportExample& example, std::string_view image_base64,
                    bool compat_reference);
// One JSON Lines row (with '\n').
void append_jsonl_row(std::string& out, const ExportExample& example, const Record& record,
                      std::string_view image_path);

struct ExportFile {
  std::string name;  // inside output_dir
  std::string split;
  ExportModule module = ExportModule::kVg;
  std::size_t rows = 0;
  std::size_t bytes = 0;
};

struct ExportReport {
  std::size_t records = 0;
  std::vector<Error> errors;          // input errors: nothing is written when there are any
  std::vector<ExportFile> files;      // in the order they were started
  ExampleCounts counts;
  std::size_t image_reads = 0;        // image files read
  std::size_t image_rereads = 0;      // of those, files read before and evicted from the cache
  std::size_t image_cache_hits = 0;
  std::size_t peak_cache_bytes = 0;
  std::size_t skipped_by_split = 0;   // (record, module) pairs whose split the module does not take
  // One line per kind of repair or omission, with its count (empty when none).
  std::vector<std::string> warnings() const;
  // True when examples had to be left out (exit code 1 at the CLI).
  bool has_omissions() const;
};

// Reads `dataset` once and writes every selected module's files into `output_dir`, plus
// export.json (the options used, the counts and the files). Files appear atomically and only
// when the whole run succeeded.
ExportReport export_dataset(const ExportOptions& options);

}  // namespace imdial::converters
