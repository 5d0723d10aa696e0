#include "imdial/runtime/run.h"

#include "imdial/eval/score.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/media_paths.h"

namespace imdial::runtime {

Status RunOptions::check() const {
  if (dataset.empty()) return make_error("a dataset is needed", "DATASET");
  if (modules.empty()) return make_error("--modules SPEC is needed (process:CMD, recorded:FILE, baseline:MODEL)", "--modules");
  if (output.empty()) return make_error("-o TRACES.jsonl is needed", "-o");
  if (auto s = check_user_name(user); !s) return s;
  if (!draw.empty() && id.empty()) return make_error("--draw draws one dialogue: give --id", "--draw");
  if (!(timeout_seconds > 0)) return make_error("the timeout must be positive", "--timeout");
  return dialogue.check();
}

Result<RunSummary> run(const RunOptions& o) {
  if (auto s = o.check(); !s) return s.error();
  auto data = read_imdial_file(o.dataset);
  if (!data.ok()) return data.errors.front();
  std::vector<const Record*> records;
  for (const Record& r : data.records)
    if (o.id.empty() || r.id == o.id) records.push_back(&r);
  if (records.empty()) {
    if (!o.id.empty()) {
      Error e = make_error("no record with id '" + o.id + "'", "--id");
      e.file = o.dataset.string();
      return e;
    }
  }
  // Every output is opened before the run: a path that cannot be written fails the command before
  // any work, and a failed run leaves every output as it was.
  AtomicFile out_file, record_file;
  if (auto s = out_file.open(o.output); !s) return s.error();
  if (!o.record.empty())
    if (auto s = record_file.open(o.record); !s) return s.error();
  if (!o.draw.empty()) {
    AtomicFile probe;
    if (auto s = probe.open(o.draw); !s) return s.error();
  }
  if (backend_reads_images(o.modules) || !o.draw.empty())
    for (const Record* r : records)
      if (auto s = check_image_file(o.dataset, *r, o.roots); !s)
        return file_error(o.dataset.string(), s.error().message, s.error().field);
  auto opened = open_backend(o.modules, {.timeout_seconds = o.timeout_seconds});
  if (!opened) return opened.error();
  std::unique_ptr<ModuleBackend> backend = std::move(*opened);
  RecordingBackend* recorder = nullptr;
  if (!o.record.empty()) {
    auto rec = std::make_unique<RecordingBackend>(std::move(backend));
    recorder = rec.get();
    backend = std::move(rec);
  }
  auto user = make_user({.name = o.user,
                          .oracle = {.hint = o.oracle_hint, .seed = o.dialogue.seed},
                          .terminal_in = o.terminal_in,
                          .terminal_out = o.terminal_out});
  if (!user) return user.error();

  const std::vector<std::pair<std::string, std::string>> extra = {
      {"modules", o.modules}, {"user", o.user + (o.oracle_hint && is_simulated_user(o.user) ? "+hint" : "")}};
  RunSummary summary;
  std::string out;
  std::optional<Trace> last;
  for (const Record* r : records) {
    const Scene scene = make_scene(*r, o.dataset, o.roots);
    auto trace = run_dialogue(*r, scene, *backend, user->get(), o.dialogue);
    if (!trace) {
      (void)backend->close();
      return trace.error();
    }
    out += format_trace(*trace, extra);
    out += '\n';
    ++summary.dialogues;
    summary.trips += trace->trips;
    if (trace->target) {
      ++summary.with_target;
      if (eval::accuracy_hit(trace->box, *trace->target, 0.5, eval::HitRule::kReference, o.dialogue.iou)) ++summary.hits;
    }
    last = std::move(*trace);
  }
  if (auto s = backend->close(); !s) return s.error();
  out_file.stream() << out;
  if (recorder) record_file.stream() << recorder->text();
  if (auto s = out_file.commit(); !s) return s.error();
  if (recorder)
    if (auto s = record_file.commit(); !s) return s.error();
  if (!o.draw.empty() && last) {
    const Record& r = *records.front();
    if (auto s = draw_trace(*last, r, image_path(o.dataset, r.image.file, o.roots), o.draw); !s) return s.error();
  }
  return summary;
}

}  // namespace imdial::runtime
