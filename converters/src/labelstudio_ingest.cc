// Ingest: a Label Studio JSON / JSON_MIN export -> IM-Dial records (converters/LABELSTUDIO.md).
// The pipeline: the export is read in chunks of tasks, worker threads turn each chunk into records
// and findings (labelstudio_ingest_task.h), and the chunks are committed in file order into the
// output and the report. The entry points and the report's text are here too.
#include <algorithm>
#include <chrono>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <sstream>
#include <unordered_set>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/json.h"
#include "imdial/formats/ordered_pool.h"
#include "imdial/formats/text.h"
#include "labelstudio_ingest_task.h"

namespace imdial::converters {

Result<AnnotationChoice> parse_annotation_choice(std::string_view text) {
  if (text == "single") return AnnotationChoice::kSingle;
  if (text == "latest") return AnnotationChoice::kLatest;
  if (text == "ground-truth") return AnnotationChoice::kGroundTruth;
  if (text == "each") return AnnotationChoice::kEach;
  return make_error("unknown choice '" + std::string(text) + "' (expected single, latest, ground-truth or each)",
                    "--annotations");
}

Status IngestOptions::check() const {
  if (input.empty()) return make_error("no export file", "EXPORT");
  if (!images_dir.empty() && !std::filesystem::is_directory(images_dir))
    return make_error("'" + images_dir.string() + "' is not a folder", "--images");
  if (!clouds_dir.empty() && !std::filesystem::is_directory(clouds_dir))
    return make_error("'" + clouds_dir.string() + "' is not a folder", "--clouds");
  if (max_errors == 0) return make_error("must be at least 1", "max_errors");
  return {};
}

namespace {

using ls::BatchResult;
using ls::Emitted;

// Chunks of tasks (about 4 MiB) are ingested on worker threads, each with its own TaskIngester
// and parser, and committed in file order: the image-size checks, duplicate ids, the output, the
// report's order and the max_errors cut do not depend on the thread count.
class IngestPipeline {
 public:
  // With `sink` (opened by the caller), the records stream into it; the caller commits or drops it.
  IngestPipeline(const IngestOptions& options, const LabelStudioMapping& mapping, std::string_view file, AtomicFile* sink)
      : opt_(options), file_(file), sink_(sink) {
    const unsigned threads = options.threads == 0 ? default_parse_threads() : options.threads;
    parsers_.resize(threads);
    for (unsigned i = 0; i < threads; ++i)
      workers_.push_back(std::make_unique<ls::TaskIngester>(options, mapping, file_, images_));
  }

  // Ingests every chunk `source` hands out.
  IngestReport run(const std::function<Status(const ls::TaskChunkFn&)>& source) {
    OrderedPool<ls::TaskChunk, BatchResult> pool(
        static_cast<unsigned>(workers_.size()), [&](ls::TaskChunk& chunk, unsigned w) { return work(chunk, w); },
        [&](BatchResult&& b) { return merge(std::move(b)); });
    std::size_t seen = 0;  // tasks the splitter found
    Status st = source([&](ls::TaskChunk& chunk) {
      seen += chunk.tasks.size();
      // After the max_errors cut the rest is only split, to say how many tasks were not read.
      if (pool.stopped()) return cut_ && !failure_;
      pool.submit(std::move(chunk));
      chunk = pool.recycle();  // its buffer is refilled
      return !pool.stopped() || (cut_ && !failure_);
    });
    pool.finish();
    if (failure_) std::rethrow_exception(failure_);
    flush(true);
    // A structural error after the point where the commits stopped is not reached by a
    // sequential run either (the reading may have got there first on other threads).
    if (!st && !stopped_) {
      rep_.errors.push_back(st.error());
    }
    // Errors with no task read (the file is not an export, or its structure broke before the
    // first task): nothing else in the report means anything.
    rep_.fatal = rep_.tasks == 0 && !rep_.errors.empty();
    // An export without a task, or whose every task was skipped, gives no dataset: an error, not
    // an empty file (the report, when asked for, still lists what was skipped).
    if (rep_.errors.empty() && !cut_) {
      if (rep_.tasks == 0) {
        rep_.errors.push_back(file_error(file_, "no tasks"));
        rep_.fatal = true;
      } else if (rep_.records == 0) {
        rep_.errors.push_back(file_error(file_, "no records: every task was skipped"));
      }
    }
    if (cut_) {
      rep_.stopped_at_max_errors = true;
      if (st) rep_.tasks_not_read = seen - rep_.tasks;
    }
    if (rep_.json_min)
      rep_.warnings["JSON_MIN export: region ids, relations and per-region links are not in this format"] = 1;
    return std::move(rep_);
  }

 private:
  // One chunk's tasks, on worker `w`.
  BatchResult work(ls::TaskChunk& batch, unsigned w) {
    BatchResult out;
    {
      std::lock_guard lock(spare_mu_);
      if (!spare_lines_.empty()) {
        out.lines = std::move(spare_lines_.back());
        spare_lines_.pop_back();
      }
    }
    out.lines.clear();
    out.emitted.reserve(batch.tasks.size());
    for (const ls::TaskText& t : batch.tasks) {
      auto root = parsers_[w].parse(t, file_);
      if (!root) {
        out.part.errors.push_back(root.error());
        out.stop = true;
        break;
      }
      if (!workers_[w]->ingest(*root, t, out)) break;  // too many errors in this batch alone
    }
    return out;
  }

  // The record's export size against its image's decoded size; nullopt when they agree.
  std::optional<Error> image_check_error(const Emitted& e) const {
    const Result<Size>& decoded = e.check->image->size.get();
    std::optional<Error> bad;
    if (!decoded) {
      bad = decoded.error();
    } else if (*decoded != e.check->size) {
      const Size& d = *decoded;
      const Size& x = e.check->size;
      const bool swapped = d.width == x.height && d.height == x.width;
      bad = make_error("the export says " + std::to_string(x.width) + "x" + std::to_string(x.height) + " but '" +
                           e.check->file + "' decodes to " + std::to_string(d.width) + "x" + std::to_string(d.height) +
                           (swapped ? " (width and height swapped: EXIF orientation not applied on one side)" : ""),
                       e.where + ": original_width/original_height");
    }
    if (bad) {
      if (bad->file.empty()) bad->file = file_;
      if (bad->offset < 0) bad->offset = static_cast<std::int64_t>(e.offset);
    }
    return bad;
  }

  // Commits one batch, in file order: its records' image checks, duplicate ids, the output, and
  // its counts and findings. False to stop.
  bool commit(BatchResult& b) {
    auto error = b.part.errors.begin();
    auto errors_upto = [&](std::size_t n) {
      for (; error != b.part.errors.begin() + static_cast<std::ptrdiff_t>(n); ++error) rep_.errors.push_back(std::move(*error));
    };
    // Lines are written in runs: the whole batch at once when nothing in it is rejected.
    std::size_t run_begin = 0, run_end = 0;
    auto write_run = [&] {
      if (sink_ && run_end > run_begin)
        sink_->stream().write(b.lines.data() + run_begin, static_cast<std::streamsize>(run_end - run_begin));
      run_begin = run_end = 0;
    };
    for (Emitted& e : b.emitted) {
      errors_upto(e.errors_before);
      if (e.check) {
        if (auto bad = image_check_error(e)) {
          rep_.errors.push_back(std::move(*bad));
          continue;
        }
      }
      if (!ids_.insert(e.id).second) {
        Error d = make_error("duplicate record id '" + e.id +
                                 "' (a task id twice, e.g. one JSON_MIN record per annotation: use --annotations each)",
                             e.where);
        d.file = file_;
        d.offset = static_cast<std::int64_t>(e.offset);
        rep_.errors.push_back(std::move(d));
        continue;
      }
      ++rep_.records;
      if (sink_ && rep_.errors.empty()) {
        if (run_end != e.line_begin) write_run();
        if (run_end == run_begin) run_begin = e.line_begin;
        run_end = e.line_begin + e.line_size;
      }
      if (opt_.keep_records) rep_.dataset.push_back(std::move(*e.record));
    }
    if (rep_.errors.empty()) write_run();
    if (sink_) sink_->start_writeback();
    {
      std::lock_guard lock(spare_mu_);
      spare_lines_.push_back(std::move(b.lines));
    }
    errors_upto(b.part.errors.size());
    rep_.tasks += b.part.tasks;
    rep_.json_min = rep_.json_min || b.part.json_min;
    rep_.ignored_predictions += b.part.ignored_predictions;
    rep_.ignored_drafts += b.part.ignored_drafts;
    std::move(b.part.skipped.begin(), b.part.skipped.end(), std::back_inserter(rep_.skipped));
    for (const auto& [kind, n] : b.part.warnings) rep_.warnings[kind] += n;
    for (std::string& d : b.part.warning_details)
      if (rep_.warning_details.size() < 100) rep_.warning_details.push_back(std::move(d));
    if (rep_.errors.size() >= opt_.max_errors) {
      rep_.errors.resize(opt_.max_errors);
      cut_ = true;
      return false;
    }
    return !b.stop;
  }

  // Batches wait in `pending_`, in order, until the images their records are checked against are
  // decoded: while the first decode loads the codecs, reading and the workers go on. What is
  // committed, and in which order, is the same as committing each batch as it comes.
  static bool decoded(const BatchResult& b) {
    return std::all_of(b.emitted.begin(), b.emitted.end(), [](const Emitted& e) {
      return !e.check || e.check->image->size.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
    });
  }
  void flush(bool wait) {
    while (!stopped_ && !pending_.empty() && (wait || decoded(pending_.front()))) {
      if (!commit(pending_.front())) stopped_ = true;
      pending_.pop_front();
    }
    if (stopped_) pending_.clear();
  }
  bool merge(BatchResult&& b) {
    if (stopped_) return false;
    pending_.push_back(std::move(b));
    try {
      flush(false);
    } catch (...) {  // never through the pool: it would leave its threads running
      failure_ = std::current_exception();
      stopped_ = true;
    }
    return !stopped_;
  }

  const IngestOptions& opt_;
  std::string file_;
  AtomicFile* sink_;
  ls::ImageFactsCache images_;  // before the workers, which use it
  std::vector<std::unique_ptr<ls::TaskIngester>> workers_;
  std::vector<ls::TaskParser> parsers_;
  IngestReport rep_;
  std::unordered_set<std::string> ids_;
  // Line buffers go back and forth between the workers and commit(), so each is grown (and its
  // pages faulted in) once, not once per chunk.
  std::mutex spare_mu_;
  std::vector<std::string> spare_lines_;
  std::deque<BatchResult> pending_;
  bool stopped_ = false;
  bool cut_ = false;  // stopped at max_errors
  std::exception_ptr failure_;  // from a decode (e.g. no codecs): rethrown after the pool is done
};

Result<LabelStudioMapping> load_mapping(const IngestOptions& opt) {
  if (opt.mapping_file.empty()) return default_labelstudio_mapping();
  return read_labelstudio_mapping(opt.mapping_file);
}

// Checks the options and the mapping, opens `sink` when given, and runs the pipeline.
IngestReport run(const IngestOptions& options, std::string_view file,
                 const std::function<Status(const ls::TaskChunkFn&)>& source, AtomicFile* sink = nullptr) {
  IngestReport rep;
  auto fail = [&](Error e) {
    rep.errors.push_back(std::move(e));
    rep.fatal = true;
    return rep;
  };
  if (auto s = options.check(); !s) return fail(s.error());
  auto mapping = load_mapping(options);
  if (!mapping) return fail(mapping.error());
  IngestOptions o = options;
  if (!o.categories_file.empty() && !o.categories) {
    auto list = CategoryList::load(o.categories_file);
    if (!list) return fail(list.error());
    o.categories = std::make_shared<const CategoryList>(std::move(*list));
  }
  if (sink) {
    if (auto s = sink->open(o.output); !s) return fail(s.error());
  }
  IngestPipeline pipeline(o, *mapping, file, sink);
  return pipeline.run(source);
}

}  // namespace

IngestReport ingest_labelstudio_text(std::string_view text, std::string_view file_name, const IngestOptions& options) {
  IngestReport rep = run(options, file_name,
                         [&](const auto& each) { return ls::for_each_task_chunk_in_text(text, file_name, each); });
  rep.bytes = text.size();
  return rep;
}

IngestReport ingest_labelstudio(const IngestOptions& options) {
  std::uint64_t bytes = 0;
  const std::string file = options.input.string();
  // The report is opened first: a report that cannot be written fails the command before the
  // dataset is written, so a failed ingest leaves both outputs as they were.
  AtomicFile report;
  if (!options.report_file.empty()) {
    if (auto s = check_not_folder(options.report_file, "a file (the --report JSON)"); !s) {
      IngestReport rep;
      rep.errors.push_back(s.error());
      rep.fatal = true;
      return rep;
    }
    if (auto s = report.open(options.report_file); !s) {
      IngestReport rep;
      rep.errors.push_back(s.error());
      rep.errors.back().field = "--report";
      rep.fatal = true;
      return rep;
    }
  }
  AtomicFile out;
  IngestReport rep = run(
      options, file, [&](const auto& each) { return ls::for_each_task_chunk_in_file(options.input, each, &bytes); },
      options.output.empty() ? nullptr : &out);
  rep.bytes = bytes;
  if (rep.fatal) return rep;  // neither output is touched
  if (!options.report_file.empty()) report.stream() << rep.to_json() << '\n';
  if (rep.errors.empty() && !options.output.empty()) {
    if (auto s = out.commit(); !s) {
      rep.errors.push_back(s.error());
      return rep;
    }
  } else {
    out.abort();  // nothing is written when there are errors
  }
  // The report is written also when the ingest found errors: it lists them.
  if (!options.report_file.empty()) {
    if (auto s = report.commit(); !s) rep.errors.push_back(s.error());
  }
  return rep;
}

LoadedDataset read_labelstudio_format(std::istream& in, std::string_view file_name, const FormatContext& context) {
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = std::move(ss).str();
  IngestOptions opt;
  opt.input = std::string(file_name);
  opt.images_dir = context.images_dir;
  opt.output = context.output_path;
  opt.split = context.split;
  IngestReport rep = ingest_labelstudio_text(text, file_name, opt);
  LoadedDataset out;
  out.errors = std::move(rep.errors);
  // Skips are not errors, but the table's reader has no report: name each one so none is silent.
  for (const auto& s : rep.skipped) {
    Error e = make_error("skipped: " + s.reason + " (use imdial ingest labelstudio for a report)",
                         "task " + s.task + (s.annotation.empty() ? "" : ": annotation " + s.annotation));
    e.file = std::string(file_name);
    out.errors.push_back(std::move(e));
  }
  out.records = std::move(rep.dataset);
  out.lines.assign(out.records.size(), 0);
  return out;
}

std::string IngestReport::summary() const {
  std::string s = "labelstudio: " + plural(tasks, "task") + ", " + plural(records, "record") + ", " +
                  std::to_string(skipped.size()) + " skipped";
  std::map<std::string, std::size_t> reasons;
  for (const auto& k : skipped) {
    std::string r = k.reason.substr(0, k.reason.find(" ("));
    if (r.starts_with("incomplete")) r = "incomplete";
    ++reasons[r];
  }
  if (!reasons.empty()) {
    s += " (";
    bool first = true;
    for (const auto& [r, n] : reasons) {
      s += (first ? "" : ", ") + std::to_string(n) + " " + r;
      first = false;
    }
    s += ")";
  }
  std::size_t w = 0;
  for (const auto& [k, n] : warnings) w += n;
  s += ", " + plural(w, "warning");
  if (ignored_predictions) s += ", " + std::to_string(ignored_predictions) + " predictions ignored";
  if (ignored_drafts) s += ", " + std::to_string(ignored_drafts) + " drafts ignored";
  if (stopped_at_max_errors) {
    s += "; stopped after " + plural(errors.size(), "error");
    if (tasks_not_read) s += "; " + plural(tasks_not_read, "task") + " not read";
  } else if (!errors.empty()) {
    s += ", " + plural(errors.size(), "error");
  }
  return s;
}

std::string IngestReport::to_json() const {
  JsonWriter w;
  w.begin_object();
  w.key("tasks").value(static_cast<std::int64_t>(tasks));
  w.key("records").value(static_cast<std::int64_t>(records));
  w.key("json_min").value(json_min);
  w.key("skipped").begin_array();
  for (const auto& s : skipped) {
    w.begin_object().key("task").value(s.task);
    if (!s.annotation.empty()) w.key("annotation").value(s.annotation);
    if (!s.region.empty()) w.key("region").value(s.region);
    w.key("reason").value(s.reason).end_object();
  }
  w.end_array();
  w.key("warnings").begin_object();
  for (const auto& [k, n] : warnings) w.key(k).value(static_cast<std::int64_t>(n));
  w.end_object();
  w.key("warning_details").begin_array();
  for (const auto& d : warning_details) w.value(d);
  w.end_array();
  w.key("ignored").begin_object();
  w.key("predictions").value(static_cast<std::int64_t>(ignored_predictions));
  w.key("drafts").value(static_cast<std::int64_t>(ignored_drafts));
  w.end_object();
  w.key("errors").begin_array();
  for (const auto& e : errors) w.value(e.str());
  w.end_array();
  w.end_object();
  return w.take();
}

}  // namespace imdial::converters
