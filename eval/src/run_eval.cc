// run_eval: the dataset and the prediction files, each parsed on several threads in file order,
// into the evaluator; then the --viz folder.
#include "imdial/eval/evaluate.h"

#include <optional>
#include <utility>

#include "evaluator.h"
#include "imdial/eval/viz.h"
#include "imdial/formats/imdial_reader.h"
#include "imdial/formats/line_blocks.h"
#include "imdial/formats/lines.h"

namespace imdial::eval {
namespace {

using internal::Evaluator;
using internal::Prepared;
using internal::Target;

// The dataset as evaluation targets, through the one IM-Dial reader (so its errors are every
// command's): each record is cut down to its target on the parsing threads.
std::vector<Target> read_targets(const std::filesystem::path& path, std::vector<Error>& errors) {
  std::vector<Target> targets;
  ImdialReader reader;
  const Status read = reader.read(
      path, [](Record&& r) { return internal::target_of(r); },
      [&](Target&& t, std::int64_t) { targets.push_back(std::move(t)); });
  errors = reader.take_errors();
  if (!read) errors.push_back(read.error());
  return targets;
}

// One predictions file into the evaluator, parsed and scored on several threads, placed in order.
// `label`, when not empty, replaces every line's method; `default_method` fills lines without one.
void add_predictions_file(Evaluator& ev, const std::filesystem::path& path, const std::string& label,
                          const std::string& default_method) {
  const std::string name = path.string();
  struct Parsed {
    std::vector<Prepared> prepared;
    std::vector<Error> malformed;
    std::optional<Error> document;  // the file is a JSON document, not JSON Lines
  };
  bool any_line = false;
  const Status read = for_each_line_block_in_file(
      path, "a predictions file (JSON Lines)",
      [&](const LineBlock& block) {
        Parsed out;
        out.prepared.reserve(block.lines.size());
        std::size_t hint = 0;
        JsonDocumentCheck document_check(block);
        for (const LineBlock::Line& l : block.lines) {
          // No file name per prediction (it would be a copy per line): errors get it here.
          auto p = parse_prediction_line(block.view(l), l.overlong, {}, l.number);
          if (!p) continue;  // blank
          if ((out.document = document_check.document_error(l, p->ok(), name))) return out;
          if (!*p) {
            Error e = std::move(p->error());
            e.file = name;
            out.malformed.push_back(std::move(e));
            continue;
          }
          Prediction& pred = p->value();
          if (!label.empty()) pred.method = label;
          else if (pred.method.empty()) pred.method = default_method;
          out.prepared.push_back(ev.prepare(pred, hint));
        }
        return out;
      },
      [&](Parsed&& block) {
        if (block.document) {
          ev.add_malformed(std::move(*block.document));
          any_line = true;
          return false;
        }
        any_line = any_line || !block.malformed.empty() || !block.prepared.empty();
        for (Error& e : block.malformed) ev.add_malformed(std::move(e));
        for (Prepared& p : block.prepared) ev.place(std::move(p), name);
        return true;
      });
  if (!read) {
    ev.add_malformed(read.error());
  } else if (!any_line) {
    ev.add_malformed(file_error(name, "no predictions"));
  }
}

}  // namespace

EvalResult run_eval(const EvalOptions& o) {
  EvalResult result;
  if (auto s = o.check(); !s) {
    result.errors.push_back(s.error());
    return result;
  }
  if (o.predictions.empty()) {
    result.errors.push_back(make_error("no predictions files given", "PREDICTIONS"));
    return result;
  }
  std::vector<Error> dataset_errors;
  std::set<std::string> outside;
  Evaluator ev(internal::select_targets(read_targets(o.dataset, dataset_errors), o, outside), o);
  ev.set_outside(std::move(outside));
  if (!dataset_errors.empty()) {
    result.errors = std::move(dataset_errors);
    return result;
  }
  for (std::size_t f = 0; f < o.grasps.size(); ++f) ev.add_grasps_file(f, o.grasps[f]);
  for (std::size_t f = 0; f < o.predictions.size(); ++f) {
    const auto& file = o.predictions[f];
    // Lines without a method take --method or the file name (read_predictions_file's rule).
    add_predictions_file(ev, file, o.labels.empty() ? std::string() : o.labels[f],
                         o.method.empty() ? method_from_path(file) : o.method);
  }
  result = ev.finish(internal::file_names(o));
  if (result.report && !o.viz_dir.empty()) {
    // The viz draws whole dialogues, so it reads the files again in full (viz sets are small).
    LoadedDataset data = read_imdial_file(o.dataset);
    // The dialogues scored: with --where / --ids, the selection's only.
    auto scored = [&](const std::string& id) { return !o.selected || o.selected->count(id) > 0; };
    std::erase_if(data.records, [&](const Record& r) { return !scored(r.id); });
    std::vector<Prediction> predictions;
    for (std::size_t f = 0; f < o.predictions.size(); ++f) {
      LoadedPredictions loaded = read_predictions_file(o.predictions[f], o.method);
      for (Prediction& p : loaded.predictions) {
        if (!scored(p.id)) continue;
        if (!o.labels.empty()) p.method = o.labels[f];
        predictions.push_back(std::move(p));
      }
    }
    VizOptions v;
    v.dir = o.viz_dir;
    v.dataset_file = o.dataset;
    v.roots = o.roots;
    v.tau = o.viz_tau;
    auto viz = write_viz(data.records, predictions, *result.report, v);
    if (!viz) {
      result.errors.push_back(viz.error());
      result.report.reset();
    }
  }
  return result;
}

}  // namespace imdial::eval

