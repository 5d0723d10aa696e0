// imdial._imdial, part two: what the commands do, on files or on records in memory: validate,
// split, the training examples of export, and eval. Each calls the library function its command
// calls, so a result here is the command's result.
#include <pybind11/stl.h>

#include "bindings.h"
#include "imdial/converters/export.h"
#include "imdial/eval/evaluate.h"
#include "imdial/formats/install_layout.h"
#include "imdial/formats/media_paths.h"
#include "imdial/validators/split.h"
#include "imdial/validators/validate.h"

namespace imdial::python {
namespace {

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

MediaRoots roots_of(const py::handle& image_root) {
  MediaRoots roots;
  if (!image_root.is_none()) roots.images = to_path(image_root);
  return roots;
}

std::vector<std::string> strings_of(const py::handle& list) {
  if (list.is_none()) return {};
  if (py::isinstance<py::str>(list)) return {list.cast<std::string>()};
  return list.cast<std::vector<std::string>>();
}

// validate(path_or_records, ...) -> the findings, each the object `imdial validate --format json`
// lists.
py::object validate(const py::handle& source, bool images, const py::handle& image_root, const py::handle& only,
                    const py::handle& skip, const py::handle& dataset) {
  validators::ValidateOptions o;
  o.images = images;
  o.roots = roots_of(image_root);
  o.only = strings_of(only);
  o.skip = strings_of(skip);
  o.data_dir = data_dir();
  Result<validators::ValidationReport> report = make_error("not run");
  const bool list = py::isinstance<py::list>(source) || py::isinstance<py::tuple>(source);
  bool all_paths = list && py::len(source) > 0;
  if (list)
    for (const py::handle& x : py::reinterpret_borrow<py::iterable>(source)) all_paths = all_paths && is_path(x);
  if (list && !all_paths) {
    Records in = to_records(source, dataset);
    py::gil_scoped_release release;
    report = validators::validate_records(in.records, in.file, o);
  } else {
    if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__")) o.inputs.push_back(to_path(source));
    else for (const py::handle& p : py::reinterpret_borrow<py::iterable>(source)) o.inputs.push_back(to_path(p));
    py::gil_scoped_release release;
    report = validators::validate(o);
  }
  if (!report) raise_error(report.error());
  return json_loads(validators::format_report_json(*report))["findings"];
}

py::object split(const py::handle& input, const py::handle& output_dir, std::uint64_t seed, double val, double test_seen,
                 const py::handle& unseen_categories, double unseen_fraction) {
  validators::SplitOptions o;
  o.input = to_path(input);
  o.output_dir = to_path(output_dir);
  o.seed = seed;
  o.val = val;
  o.test_seen = test_seen;
  if (!unseen_categories.is_none()) o.unseen_categories_file = to_path(unseen_categories);
  o.unseen_fraction = unseen_fraction;
  o.data_dir = data_dir();
  ok_or_raise(o.check());
  Result<validators::SplitReport> report = make_error("not run");
  {
    py::gil_scoped_release release;
    report = validators::split_dataset(o);
  }
  if (!report) raise_error(report.error());
  if (!report->written()) {
    std::vector<Error> errors;
    for (const auto& f : report->findings) errors.push_back(make_error(f.str()));
    raise_errors(errors, "the splits do not validate, nothing was written");
  }
  return json_loads(validators::format_split_json(*report));
}

// training_examples(records, module, ...) -> the rows `imdial export` writes, one dict each: the
// keys of its JSON Lines rows (image: the resolved image path) plus `columns`, the ofa-tsv
// columns before the image column.
py::list training_examples(const py::handle& source, const std::string& module, const std::string& prompts,
                           int bins, const py::handle& quant, const std::string& compat, bool clip,
                           const py::handle& dataset, const py::handle& image_root) {
  converters::ExportOptions o;
  o.modules = value_or_raise(converters::parse_export_modules(module));
  o.bins = bins;
  if (!quant.is_none()) o.quant = value_or_raise(parse_quant_mode(quant.cast<std::string>()));
  o.compat = value_or_raise(converters::parse_export_compat(compat));
  o.clip = clip;
  o.prompts = converters::prompt_set_file(prompts);
  Quantizer q;
  q.bins = bins;
  ok_or_raise(q.check());
  const converters::ExampleSettings settings =
      converters::example_settings(o, value_or_raise(converters::load_prompt_set(o.prompts)));
  Records in = to_records(source, dataset);
  const MediaRoots roots = roots_of(image_root);
  converters::SplitIndex index;
  converters::ExampleCounts counts;
  std::size_t skipped = 0;
  std::vector<Error> errors;
  py::list rows;
  std::vector<converters::ExportExample> examples;
  for (std::size_t i = 0; i < in.records.size(); ++i) {
    Record& rec = in.records[i];
    const std::int64_t line = in.lines.empty() ? 0 : in.lines[i];
    for (Error& e : check_region_boxes(rec, clip, counts.boxes_clipped)) errors.push_back(at_line(std::move(e), in.file.string(), line));
    if (!errors.empty()) continue;
    examples.clear();
    converters::build_record_examples(rec, index.next(rec.split), o.modules, settings, counts, skipped, examples);
    if (examples.empty()) continue;
    // As export: the rows' images must be there (a DataLoader worker would fail on them later).
    if (auto found = check_image_file(in.file, rec, roots); !found) {
      errors.push_back(at_line(found.error(), in.file.string(), line));
      continue;
    }
    const std::string image = image_path(in.file, rec.image.file, roots).string();
    for (const converters::ExportExample& e : examples) {
      std::string text;
      converters::append_jsonl_row(text, e, rec, image);
      py::dict row = json_loads(text);
      row["columns"] = py::make_tuple(e.columns[0], e.columns[1], e.columns[2], e.columns[3]);
      rows.append(row);
    }
  }
  if (!errors.empty()) raise_errors(errors);
  return rows;
}

eval::EvalOptions eval_options(const py::handle& thresholds, const py::handle& by, const std::string& method,
                               const py::handle& labels, int bootstrap, std::uint64_t seed, const py::handle& compare,
                               const std::string& efficiency, const std::string& iou, const py::handle& grasps,
                               bool lenient) {
  eval::EvalOptions o;
  if (!thresholds.is_none()) o.thresholds = thresholds.cast<std::vector<double>>();
  o.by = strings_of(by);
  o.method = method;
  o.labels = strings_of(labels);
  o.bootstrap = bootstrap;
  o.seed = seed;
  o.compare = strings_of(compare);
  o.efficiency = value_or_raise(eval::parse_hit_rule(efficiency));
  o.iou = value_or_raise(eval::parse_iou_arithmetic(iou));
  if (!grasps.is_none())
    for (const py::handle& g : py::reinterpret_borrow<py::iterable>(grasps)) o.grasps.push_back(to_path(g));
  o.lenient = lenient;
  return o;
}

// evaluate(predictions, dataset, ...) -> the dict `imdial eval --format json` prints. Predictions
// are prediction files, or prediction / trace dicts (what imdial.run returns); the dataset is a
// file or records.
py::object evaluate(const py::handle& predictions, const py::handle& dataset, const eval::EvalOptions& options_in) {
  eval::EvalOptions o = options_in;
  // Owned: an iterator (a generator of traces) lets go of each item as it advances.
  std::vector<py::object> items;
  if (is_path(predictions)) items.push_back(py::reinterpret_borrow<py::object>(predictions));
  else for (const py::handle& p : py::reinterpret_borrow<py::iterable>(predictions)) items.push_back(py::reinterpret_borrow<py::object>(p));
  const bool files = !items.empty() && std::all_of(items.begin(), items.end(), [](const py::object& h) { return is_path(h); });
  eval::EvalResult result;
  if (files && is_path(dataset)) {
    for (const py::object& p : items) o.predictions.push_back(to_path(p));
    o.dataset = to_path(dataset);
    py::gil_scoped_release release;
    result = eval::run_eval(o);
  } else {
    std::vector<eval::Prediction> loaded;
    std::vector<Error> malformed;
    if (files) {
      for (const py::object& p : items) o.predictions.push_back(to_path(p));  // --labels / --grasps pair with them
      for (std::size_t f = 0; f < items.size(); ++f) {
        const auto path = to_path(items[f]);
        eval::LoadedPredictions l = eval::read_predictions_file(path, o.method.empty() ? eval::method_from_path(path) : o.method);
        for (auto& p : l.predictions) {
          if (!o.labels.empty() && f < o.labels.size()) p.method = o.labels[f];
          loaded.push_back(std::move(p));
        }
        for (auto& e : l.errors) malformed.push_back(std::move(e));
      }
    } else {
      py::object dumps = py::module_::import("json").attr("dumps");
      std::int64_t n = 0;
      for (const py::object& p : items) {
        ++n;
        if (!py::isinstance<py::dict>(p)) raise_error(make_error("a prediction is a dict (a prediction line or an imdial.run trace)", "predictions[" + std::to_string(n - 1) + "]"));
        auto parsed = eval::parse_prediction(dumps(p, py::arg("allow_nan") = false).cast<std::string>(), "<predictions>", n);
        if (!parsed) {
          malformed.push_back(parsed.error());
          continue;
        }
        if (parsed->method.empty()) parsed->method = o.method.empty() ? "predictions" : o.method;
        loaded.push_back(std::move(*parsed));
      }
    }
    Records in = to_records(dataset, py::none());
    o.dataset = in.file;
    py::gil_scoped_release release;
    result = eval::evaluate(in.records, loaded, o, std::move(malformed));
  }
  if (!result.report) raise_errors(result.errors, "nothing was evaluated");
  if (!result.errors.empty() && !o.lenient) raise_errors(result.errors);
  return json_loads(eval::render_report(*result.report, eval::ReportFormat::kJson));
}

}  // namespace

void bind_operations(py::module_& m) {
  const validators::ValidateOptions vd;
  m.def("validate", &validate, py::arg("source"), py::kw_only(), py::arg("images") = vd.images,
        py::arg("image_root") = py::none(), py::arg("only") = py::none(), py::arg("skip") = py::none(),
        py::arg("dataset") = py::none(),
        "The rule catalogue (validators/RULES.md) over a file, several files, or a list of records (dataset: the "
        "file their image paths resolve against): the findings `imdial validate --format json` lists.");
  const validators::SplitOptions sd;
  m.def("split", &split, py::arg("input"), py::arg("output_dir"), py::kw_only(), py::arg("seed") = sd.seed,
        py::arg("val") = sd.val, py::arg("test_seen") = sd.test_seen, py::arg("unseen_categories") = py::none(),
        py::arg("unseen_fraction") = sd.unseen_fraction,
        "`imdial split`: one file per split and manifest.json in output_dir, byte-identical to the CLI's for a seed; "
        "returns its --format json report.");
  const converters::ExportOptions ed;
  m.def("training_examples", &training_examples, py::arg("records"), py::arg("module") = "vg", py::kw_only(),
        py::arg("prompts") = "reference", py::arg("bins") = ed.bins, py::arg("quant") = py::none(),
        py::arg("compat") = "none", py::arg("clip") = ed.clip, py::arg("dataset") = py::none(),
        py::arg("image_root") = py::none(),
        "The rows `imdial export MODULE` writes (module: vg, qgen, aint, eval or all), in its order: each the "
        "dict of its --as jsonl row, with `columns` (the ofa-tsv columns before the image).");
  const eval::EvalOptions ev;
  m.def("evaluate", [](const py::handle& predictions, const py::handle& dataset, const py::handle& thresholds,
                       const py::handle& by, const std::string& method, const py::handle& labels, int bootstrap,
                       std::uint64_t seed, const py::handle& compare, const std::string& efficiency,
                       const std::string& iou, const py::handle& grasps, bool lenient) {
    return evaluate(predictions, dataset,
                    eval_options(thresholds, by, method, labels, bootstrap, seed, compare, efficiency, iou, grasps, lenient));
  }, py::arg("predictions"), py::arg("dataset"), py::kw_only(), py::arg("thresholds") = ev.thresholds,
        py::arg("by") = py::none(), py::arg("method") = ev.method, py::arg("labels") = py::none(),
        py::arg("bootstrap") = ev.bootstrap, py::arg("seed") = ev.seed, py::arg("compare") = py::none(),
        py::arg("efficiency") = std::string(eval::to_string(ev.efficiency)),
        py::arg("iou") = std::string(eval::to_string(ev.iou)), py::arg("grasps") = py::none(),
        py::arg("lenient") = ev.lenient,
        "`imdial eval`: predictions (files, or dicts such as imdial.run's traces) against a dataset (a file or "
        "records); returns the dict `imdial eval --format json` prints.");
}

}  // namespace imdial::python
