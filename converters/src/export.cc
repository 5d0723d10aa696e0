#include "imdial/converters/export.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>

#include "export_output.h"
#include "imdial/converters/export_tsv.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/hash.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/imdial_reader.h"
#include "imdial/formats/json.h"
#include "imdial/formats/media_paths.h"

namespace imdial::converters {

std::string_view to_string(ExportModule m) {
  switch (m) {
    case ExportModule::kVg: return "vg";
    case ExportModule::kQgen: return "qgen";
    case ExportModule::kAint: return "aint";
    case ExportModule::kEval: return "eval";
  }
  return "vg";
}

std::string_view reference_file_part(ExportModule m) {
  switch (m) {
    case ExportModule::kVg: return "vg";
    case ExportModule::kQgen: return "questioner";
    case ExportModule::kAint: return "answerer";
    case ExportModule::kEval: return "common";
  }
  return "vg";
}

Result<std::vector<ExportModule>> parse_export_modules(std::string_view text) {
  if (text == "all") return std::vector<ExportModule>(kAllExportModules.begin(), kAllExportModules.end());
  for (ExportModule m : kAllExportModules)
    if (text == to_string(m)) return std::vector<ExportModule>{m};
  return make_error("unknown module '" + std::string(text) + "' (expected vg, qgen, aint, eval or all)");
}

Result<ExportFormat> parse_export_format(std::string_view text) {
  if (text == "ofa-tsv") return ExportFormat::kOfaTsv;
  if (text == "jsonl") return ExportFormat::kJsonl;
  return make_error("unknown export format '" + std::string(text) + "' (expected ofa-tsv or jsonl)", "--format");
}

std::string_view to_string(ExportFormat f) { return f == ExportFormat::kOfaTsv ? "ofa-tsv" : "jsonl"; }

Result<ExportCompat> parse_export_compat(std::string_view text) {
  if (text == "none") return ExportCompat::kNone;
  if (text == "reference") return ExportCompat::kReference;
  return make_error("unknown compatibility mode '" + std::string(text) + "' (expected reference or none)",
                    "--compat");
}

std::string split_file_stem(Split split) {
  std::string s(to_string(split));
  std::replace(s.begin(), s.end(), '-', '_');
  return s;
}

Status ExportOptions::check() const {
  if (dataset.empty()) return make_error("no dataset given", "DATASET");
  if (output_dir.empty()) return make_error("no output folder given", "-o");
  if (modules.empty()) return make_error("no module selected", "MODULE");
  if (prompts.empty()) return make_error("no prompt set given", "--prompts");
  Quantizer q;
  q.bins = bins;
  if (auto s = q.check(); !s) return make_error(s.error().message, "--bins");
  return {};
}

// ---------------------------------------------------------------------------------------------
// Examples

namespace {

bool module_takes(ExportModule m, Split split) {
  if (m == ExportModule::kEval) return split == Split::kVal || is_test_split(split);
  return !is_test_split(split);
}

std::string join_slash(std::span<const std::string> texts) {
  std::string out;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    if (i) out += '/';
    out += texts[i];
  }
  return out;
}

// The boxes' <bin_k> tokens. Every box is inside its image here (export_dataset checks or clips
// each record's boxes first).
std::string tokens_of(const Quantizer& q, std::span<const Box> boxes, Size size,
                      std::vector<std::array<int, 4>>& bins) {
  std::string out;
  for (const Box& b : boxes) {
    auto k = q.to_bins(b, size);
    bins.push_back(k);
    for (int v : k) {
      if (!out.empty()) out += ' ';
      out += bin_token(v);
    }
  }
  return out;
}

// The record's texts as the rows carry them: `history` for the '/'-joined dialogue columns
// ([utterance, q1, a1, ...]), `questions`/`answers` for the columns that hold one text.
struct RecordTexts {
  std::vector<std::string> history;
  std::vector<std::string> questions;
  std::vector<std::string> answers;
};

RecordTexts record_texts(const Record& rec, const ExampleSettings& s, ExampleCounts& counts) {
  RecordTexts t;
  auto repaired = [&](const std::string& raw, bool history) {
    std::string x = raw;
    if (s.repair_texts) {
      counts.row_breaks_replaced += replace_row_breaks(x);
      if (history) counts.slashes_replaced += replace_history_slashes(x);
    }
    return x;
  };
  t.history.push_back(repaired(rec.utterance, true));
  for (const Round& r : rec.rounds) {
    t.history.push_back(repaired(r.question, true));
    t.history.push_back(repaired(r.answer, true));
    // Counted once per text: the single-text columns repeat the history's repairs of breaks.
    std::string q = r.question, a = r.answer;
    if (s.repair_texts) {
      replace_row_breaks(q);
      replace_row_breaks(a);
    }
    t.questions.push_back(std::move(q));
    t.answers.push_back(std::move(a));
  }
  return t;
}

}  // namespace

void count_text_repairs(const Record& rec, const ExampleSettings& s, ExampleCounts& counts) {
  (void)record_texts(rec, s, counts);
}

void build_examples(const Record& rec, std::int64_t index, ExportModule module, const ExampleSettings& s,
                    ExampleCounts& counts, std::vector<ExportExample>& out) {
  if (!module_takes(module, rec.split)) return;
  ExampleCounts local;  // text repairs are counted once per record by count_text_repairs
  RecordTexts t = record_texts(rec, s, local);
  const bool compat = s.compat_reference;
  const Size size = rec.image.size();
  const int n_rounds = static_cast<int>(rec.rounds.size());
  // The reference holds one round (question1/answer1); its r for round 1 is the target box.
  const int rounds_used = compat ? std::min(n_rounds, 1) : n_rounds;
  const std::string idx = std::to_string(index);
  const NumberStyle plain = compat ? NumberStyle::kPython : NumberStyle::kShortest;
  auto region = [&](int i) { return rec.regions.at(static_cast<std::size_t>(i)).box; };
  auto history = [&](int n) { return std::span<const std::string>(t.history.data(), static_cast<std::size_t>(2 * n + 1)); };
  auto start = [&](int round, const Quantizer& q) -> ExportExample& {
    ExportExample& e = out.emplace_back();
    e.module = module;
    e.round = round;
    e.index = index;
    e.quant = q;
    return e;
  };

  switch (module) {
    case ExportModule::kVg:
      for (int n = 0; n <= rounds_used; ++n) {
        std::vector<int> ids = n == 0 ? rec.candidates
                                      : (compat ? std::vector<int>{rec.target} : rec.rounds[n - 1].candidates);
        if (ids.empty()) {
          ++counts.empty_candidate_sets;
          continue;
        }
        std::vector<Box> boxes;
        for (int i : ids) boxes.push_back(region(i));
        std::stable_sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a.x1 < b.x1; });
        if (boxes.size() > 5) ++counts.over_five_boxes;
        ExportExample& e = start(n, s.vg_quant);
        e.columns = {idx, idx, format_box_numbers(boxes, compat && n == 0 ? NumberStyle::kNumpy : plain),
                     join_slash(history(n))};
        e.source = vg_source(s.prompts, history(n));
        e.target = tokens_of(s.vg_quant, boxes, size, e.bins);
        e.boxes = std::move(boxes);
      }
      break;
    case ExportModule::kQgen:
      for (int n = 1; n <= rounds_used; ++n) {
        Box r;
        if (compat) {
          if (rec.candidates.empty()) {
            ++counts.no_question_region;
            continue;
          }
          r = region(rec.candidates.front());
        } else {
          r = region(rec.rounds[n - 1].ask);
        }
        ExportExample& e = start(n, s.qa_quant);
        e.boxes = {r};
        const std::string tokens = tokens_of(s.qa_quant, e.boxes, size, e.bins);
        e.columns = {idx, join_slash(history(n - 1)), format_box_numbers(e.boxes, plain), t.questions[n - 1]};
        e.source = qgen_source(s.prompts, history(n - 1), tokens);
        e.target = t.questions[n - 1];
      }
      break;
    case ExportModule::kAint:
      for (int n = 1; n <= rounds_used; ++n) {
        ExportExample& e = start(n, s.qa_quant);
        e.boxes = {region(rec.target)};
        const std::string tokens = tokens_of(s.qa_quant, e.boxes, size, e.bins);
        e.columns = {idx, t.questions[n - 1], format_box_numbers(e.boxes, plain), t.answers[n - 1]};
        e.source = aint_source(s.prompts, t.questions[n - 1], tokens);
        e.target = t.answers[n - 1];
      }
      break;
    case ExportModule::kEval:
      if (is_test_split(rec.split)) {
        if (rec.candidates.empty()) {
          ++counts.empty_candidate_sets;
          break;
        }
        ExportExample& e = start(0, s.qa_quant);
        for (int i : rec.candidates) e.boxes.push_back(region(i));  // file order, as the reference
        e.columns = {idx, idx, format_box_numbers(e.boxes, plain), t.history[0]};
        e.source = vg_source(s.prompts, history(0));
        e.target = tokens_of(s.qa_quant, e.boxes, size, e.bins);
      } else {
        ExportExample& e = start(rounds_used, s.qa_quant);
        e.boxes = {region(rec.target)};
        e.columns = {idx, idx, format_box_numbers(e.boxes, plain), join_slash(history(rounds_used))};
        e.source = vg_source(s.prompts, history(rounds_used));
        e.target = tokens_of(s.qa_quant, e.boxes, size, e.bins);
      }
      break;
  }
}

namespace {
// The columns before the image column, each followed by a tab.
void append_tsv_prefix(std::string& out, const ExportExample& e, bool compat) {
  for (const std::string& c : e.columns) {
    if (compat) append_csv_field(out, c);
    else out += c;
    out += '\t';
  }
}
std::string_view tsv_line_end(bool compat) { return compat ? "\r\n" : "\n"; }
}  // namespace

void append_tsv_row(std::string& out, const ExportExample& e, std::string_view image_base64, bool compat) {
  append_tsv_prefix(out, e, compat);
  out += image_base64;  // base64 never needs quoting
  out += tsv_line_end(compat);
}

void append_jsonl_row(std::string& out, const ExportExample& e, const Record& rec, std::string_view image_path) {
  JsonWriter w;
  w.begin_object();
  w.key("id").value(rec.id);
  w.key("split").value(to_string(rec.split));
  w.key("module").value(to_string(e.module));
  w.key("round").value(e.round);
  w.key("index").value(e.index);
  w.key("source").value(e.source);
  w.key("target").value(e.target);
  w.key("image").value(image_path);
  w.key("image_size").begin_array().value(rec.image.width).value(rec.image.height).end_array();
  w.key("boxes").begin_array();
  for (const Box& b : e.boxes) w.value(b);
  w.end_array();
  w.key("bins").begin_array();
  for (const auto& k : e.bins) w.begin_array().value(k[0]).value(k[1]).value(k[2]).value(k[3]).end_array();
  w.end_array();
  w.key("quant").begin_object().key("bins").value(e.quant.bins).key("mode").value(to_string(e.quant.mode)).end_object();
  w.end_object();
  out += w.str();
  out += '\n';
}

std::vector<std::string> ExportReport::warnings() const {
  std::vector<std::string> w;
  auto add = [&](std::size_t n, const std::string& what) {
    if (n) w.push_back(std::to_string(n) + " " + what);
  };
  add(counts.row_breaks_replaced, "tabs or line breaks inside texts replaced by spaces (they would break an OFA TSV row)");
  add(counts.slashes_replaced, "'/' inside dialogue texts replaced by spaces (OFA's loaders split the history on '/')");
  add(counts.empty_candidate_sets, "examples not exported: empty candidate set");
  add(counts.over_five_boxes, "VG targets with more than 5 boxes (beyond the reference's 20-token generation limit)");
  add(counts.rounds_beyond_first, "rounds beyond the first not exported (--compat reference holds one round)");
  add(counts.no_question_region, "Q-gen examples not exported: no first candidate to ask about (--compat reference)");
  add(counts.boxes_clipped, "region boxes reaching outside their image clipped to it (--clip)");
  add(image_rereads, "image files read again after eviction from the image cache (raise --image-cache-mb)");
  return w;
}

bool ExportReport::has_omissions() const {
  return counts.empty_candidate_sets || counts.rounds_beyond_first || counts.no_question_region;
}

// ---------------------------------------------------------------------------------------------
// The run

namespace {

std::string image_path_for_jsonl(const std::filesystem::path& image, const std::filesystem::path& output_dir) {
  return path_from(output_dir, image);
}

std::string export_manifest(const ExportOptions& o, const ExampleSettings& s, const ExportReport& r,
                            const std::string& prompts_sha256) {
  JsonWriter w(JsonWriter::Style::kPython);
  w.begin_object();
  w.key("command").value("imdial export");
  w.key("dataset").value(o.dataset.string());
  w.key("modules").begin_array();
  for (ExportModule m : o.modules) w.value(to_string(m));
  w.end_array();
  w.key("format").value(to_string(o.format));
  w.key("compat").value(o.compat == ExportCompat::kReference ? "reference" : "none");
  w.key("bins").value(o.bins);
  w.key("quant").begin_object().key("vg").value(to_string(s.vg_quant.mode));
  w.key("qgen_aint_eval").value(to_string(s.qa_quant.mode)).end_object();
  w.key("prompts").begin_object().key("file").value(o.prompts.string()).key("name").value(s.prompts.name);
  w.key("sha256").value(prompts_sha256).end_object();
  w.key("shard_size").value(static_cast<std::int64_t>(o.shard_size));
  w.key("records").value(static_cast<std::int64_t>(r.records));
  w.key("counts").begin_object();
  w.key("row_breaks_replaced").value(static_cast<std::int64_t>(r.counts.row_breaks_replaced));
  w.key("slashes_replaced").value(static_cast<std::int64_t>(r.counts.slashes_replaced));
  w.key("empty_candidate_sets").value(static_cast<std::int64_t>(r.counts.empty_candidate_sets));
  w.key("over_five_boxes").value(static_cast<std::int64_t>(r.counts.over_five_boxes));
  w.key("rounds_beyond_first").value(static_cast<std::int64_t>(r.counts.rounds_beyond_first));
  w.key("no_question_region").value(static_cast<std::int64_t>(r.counts.no_question_region));
  w.key("boxes_clipped").value(static_cast<std::int64_t>(r.counts.boxes_clipped));
  w.key("skipped_by_split").value(static_cast<std::int64_t>(r.skipped_by_split));
  w.end_object();
  w.key("images").begin_object().key("reads").value(static_cast<std::int64_t>(r.image_reads));
  w.key("rereads").value(static_cast<std::int64_t>(r.image_rereads));
  w.key("cache_hits").value(static_cast<std::int64_t>(r.image_cache_hits)).end_object();
  w.key("files").begin_array();
  for (const ExportFile& f : r.files) {
    w.begin_object().key("name").value(f.name).key("split").value(f.split).key("module").value(to_string(f.module));
    w.key("rows").value(static_cast<std::int64_t>(f.rows)).key("bytes").value(static_cast<std::int64_t>(f.bytes));
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return w.str() + "\n";
}

}  // namespace

ExampleSettings example_settings(const ExportOptions& o, PromptSet prompts) {
  const bool compat = o.compat == ExportCompat::kReference;
  ExampleSettings settings;
  settings.prompts = std::move(prompts);
  settings.vg_quant = {o.bins, o.quant.value_or(compat ? QuantMode::kFloor : QuantMode::kRound)};
  settings.qa_quant = {o.bins, o.quant.value_or(QuantMode::kRound)};
  settings.compat_reference = compat;
  settings.repair_texts = !compat;
  return settings;
}

bool build_record_examples(const Record& rec, std::int64_t index, std::span<const ExportModule> modules,
                           const ExampleSettings& settings, ExampleCounts& counts, std::size_t& skipped_by_split,
                           std::vector<ExportExample>& out) {
  bool any_module = false;
  for (ExportModule m : modules) {
    if (!module_takes(m, rec.split)) {
      ++skipped_by_split;
      continue;
    }
    any_module = true;
    build_examples(rec, index, m, settings, counts, out);
  }
  if (any_module) {
    if (settings.compat_reference && rec.rounds.size() > 1) counts.rounds_beyond_first += rec.rounds.size() - 1;
    count_text_repairs(rec, settings, counts);
  }
  return any_module;
}

ExportReport export_dataset(const ExportOptions& o) {
  ExportReport report;
  if (auto s = o.check(); !s) {
    report.errors.push_back(s.error());
    return report;
  }
  auto prompt_text = read_input(o.prompts, "a prompt file (JSON)", false);
  if (!prompt_text) {
    report.errors.push_back(prompt_text.error());
    return report;
  }
  auto prompts = parse_prompt_set(*prompt_text, o.prompts.string());
  if (!prompts) {
    report.errors.push_back(prompts.error());
    return report;
  }
  const bool compat = o.compat == ExportCompat::kReference;
  const ExampleSettings settings = example_settings(o, std::move(prompts).value());

  std::ifstream in;
  if (auto s = ImdialReader::open(o.dataset, in); !s) {
    report.errors.push_back(s.error());
    return report;
  }
  const bool tsv = o.format == ExportFormat::kOfaTsv;
  OutputSet outputs(o.output_dir, tsv ? ".tsv" : ".jsonl", o.shard_size, report);
  if (auto s = outputs.open(); !s) {
    report.errors.push_back(s.error());
    return report;
  }
  Base64ImageCache images(o.image_cache_bytes);
  // Unique ids are not checked here: that needs memory per record (imdial validate checks them).
  ReadOptions read_options;
  read_options.check_unique_ids = false;
  ImdialReader reader(read_options);
  SplitIndex split_index;  // idx column: position within the split
  std::vector<ExportExample> examples;
  std::string row;
  // Returns false (stop reading) when a write fails.
  const Status read = reader.read(in, o.dataset.string(), [&](Record&& rec, std::int64_t line) {
    ++report.records;
    for (Error& e : check_region_boxes(rec, o.clip, report.counts.boxes_clipped))
      report.errors.push_back(at_line(std::move(e), o.dataset.string(), line));
    if (!report.errors.empty()) return true;  // nothing will be written: only look for more errors
    examples.clear();
    build_record_examples(rec, split_index.next(rec.split), o.modules, settings, report.counts,
                          report.skipped_by_split, examples);
    // After an error nothing will be written: only look for more errors.
    if (examples.empty() || !report.errors.empty() || !reader.errors().empty()) return true;
    if (auto s = check_image_file(o.dataset, rec, o.roots); !s) {
      report.errors.push_back(at_line(s.error(), o.dataset.string(), line));
      return true;
    }
    const std::filesystem::path image = image_path(o.dataset, rec.image.file, o.roots);
    std::shared_ptr<const std::string> base64;
    std::string image_path;
    if (tsv) {
      auto entry = images.get(image, rec.image.sha256, report);
      if (!entry) {
        Error e = make_error(entry.error().str(), "image.file");
        e.file = o.dataset.string();
        e.line = line;
        report.errors.push_back(std::move(e));
        return true;
      }
      base64 = entry->base64;
    } else {
      image_path = image_path_for_jsonl(image, o.output_dir);
    }
    const std::string stem = split_file_stem(rec.split);
    for (const ExportExample& e : examples) {
      row.clear();
      Status s;
      if (tsv) {
        append_tsv_prefix(row, e, compat);
        s = outputs.write(stem, e.module, {row, *base64, tsv_line_end(compat)});
      } else {
        append_jsonl_row(row, e, rec, image_path);
        s = outputs.write(stem, e.module, {row});
      }
      if (!s) {
        report.errors.push_back(s.error());
        return false;
      }
    }
    return true;
  });
  for (const Error& e : reader.errors()) report.errors.push_back(e);
  if (!read) report.errors.push_back(read.error());
  if (!report.errors.empty()) {
    outputs.discard();
    report.files.clear();
    return report;
  }
  const std::string manifest = export_manifest(o, settings, report, sha256_hex(*prompt_text));
  if (auto s = outputs.commit({{"export.json", manifest}}); !s) {
    report.errors.push_back(s.error());
    report.files.clear();
  }
  return report;
}

}  // namespace imdial::converters
