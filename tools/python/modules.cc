// imdial._imdial, part three: modules written in Python. A Python object with propose, score, ask
// and interpret methods becomes a runtime::ModuleBackend (PythonModules), which
// runtime::serve_modules serves over the process protocol (runtime/PROTOCOL.md) and
// runtime::run_dialogue runs in process: the same code as `imdial module-server` and `imdial run`.
#include <pybind11/stl.h>

#include <iostream>

#include "bindings.h"
#include "imdial/runtime/dialogue.h"
#include "imdial/runtime/modules.h"
#include "imdial/runtime/protocol.h"
#include "imdial/runtime/users.h"

namespace imdial::python {
namespace {

using runtime::CallKind;
using runtime::ModuleCall;
using runtime::ModuleResult;

std::vector<double> to_scores(const py::handle& scores) {
  std::vector<double> out;
  for (const py::handle& s : py::reinterpret_borrow<py::iterable>(scores))
    out.push_back(s.is_none() ? -std::numeric_limits<double>::infinity() : s.cast<double>());
  return out;
}

// The calls go to the object's methods:
//   propose(scene, dialogue) -> (boxes, scores)      score(scene, dialogue, boxes) -> scores
//   ask(scene, dialogue, boxes) -> questions          interpret(scene, boxes, question, answer) -> scores
// An exception in a method is the call's error: served, the request gets an error answer (the
// server goes on); in process (`rethrow`), it reaches the caller of imdial.run as it was raised.
class PythonModules : public runtime::ModuleBackend {
 public:
  PythonModules(py::object object, bool rethrow) : object_(std::move(object)), rethrow_(rethrow) {
    for (const char* method : {"propose", "score", "ask", "interpret"})
      if (!py::hasattr(object_, method))
        raise_error(make_error("a modules object needs the methods propose, score, ask and interpret; it has no " +
                                   std::string(method),
                               "modules"));
    vg_scores_ = py::hasattr(object_, "propose_scores_are_vg_scores") &&
                 object_.attr("propose_scores_are_vg_scores").cast<bool>();
  }

  std::string name() const {
    if (py::hasattr(object_, "name")) return py::str(object_.attr("name"));
    return py::str(py::type::of(object_).attr("__name__"));
  }

  bool resolves_question_refs() const override { return true; }
  bool propose_scores_are_vg_scores() const override { return vg_scores_; }

  Result<std::vector<ModuleResult>> call(const runtime::Scene& scene, const std::vector<ModuleCall>& calls) override {
    ++trips_;
    std::vector<ModuleResult> results;
    for (std::size_t i = 0; i < calls.size(); ++i) {
      const ModuleCall& c = calls[i];
      const std::string where = "calls[" + std::to_string(i) + "]";
      try {
        results.push_back(one(scene, c, c.kind == CallKind::kInterpret ? runtime::question_of(calls, i, results) : c.question));
      } catch (py::error_already_set& e) {
        if (rethrow_) throw;
        return make_error(std::string(to_string(c.kind)) + ": " + e.what(), where);
      } catch (const py::cast_error& e) {
        return make_error(std::string(to_string(c.kind)) + ": the method's result has the wrong type: " + e.what(), where);
      }
      if (auto s = runtime::check_result(c, results.back(), where); !s) return s.error();
    }
    return results;
  }

 private:
  ModuleResult one(const runtime::Scene& scene, const ModuleCall& c, const std::string& question) {
    ModuleResult r;
    switch (c.kind) {
      case CallKind::kPropose: {
        py::tuple out = object_.attr("propose")(scene, c.dialogue);
        if (out.size() != 2) throw py::cast_error("propose returns (boxes, scores)");
        r.boxes = to_boxes(out[0], "propose: boxes");
        r.scores = to_scores(out[1]);
        break;
      }
      case CallKind::kScore: r.scores = to_scores(object_.attr("score")(scene, c.dialogue, c.boxes)); break;
      case CallKind::kAsk: r.questions = object_.attr("ask")(scene, c.dialogue, c.boxes).cast<std::vector<std::string>>(); break;
      case CallKind::kInterpret:
        r.scores = to_scores(object_.attr("interpret")(scene, c.boxes, question, c.answer));
        break;
    }
    return r;
  }

  py::object object_;
  bool rethrow_ = false;
  bool vg_scores_ = false;
};

void serve(const py::object& object, const py::handle& name) {
  PythonModules modules(object, false);
  runtime::ServerInfo info;
  info.name = name.is_none() ? modules.name() : name.cast<std::string>();
  // stdout carries the protocol: what Python code prints goes to stderr meanwhile.
  py::module_ sys = py::module_::import("sys");
  py::object saved = sys.attr("stdout");
  saved.attr("flush")();
  sys.attr("stdout") = sys.attr("stderr");
  const Status s = runtime::serve_modules(modules, std::cin, std::cout, info);
  sys.attr("stdout") = saved;
  ok_or_raise(s);
}

py::list run(const py::handle& source, const py::object& object, const py::handle& dataset, const std::string& user,
             bool oracle_hint, const runtime::DialogueOptions& dialogue, const py::handle& image_root,
             const py::handle& id) {
  ok_or_raise(dialogue.check());
  for (Status s : {runtime::check_user_name(user), runtime::check_simulated_user(user, "imdial.run")}) {
    if (s) continue;
    s.error().field = "user";  // the argument's name here, not the CLI's --user
    raise_error(s.error());
  }
  Records in = to_records(source, dataset);
  MediaRoots roots;
  if (!image_root.is_none()) roots.images = to_path(image_root);
  PythonModules modules(object, true);
  auto made = runtime::make_user({.name = user, .oracle = {.hint = oracle_hint, .seed = dialogue.seed}});
  if (!made) raise_error(made.error());
  const std::vector<std::pair<std::string, std::string>> extra = {
      {"modules", "python:" + modules.name()}, {"user", user + (oracle_hint ? "+hint" : "")}};
  py::object loads = py::module_::import("json").attr("loads");
  py::list traces;
  bool found = id.is_none();
  for (const Record& r : in.records) {
    if (!id.is_none() && r.id != id.cast<std::string>()) continue;
    found = true;
    const runtime::Scene scene = runtime::make_scene(r, in.file, roots);
    auto trace = runtime::run_dialogue(r, scene, modules, made->get(), dialogue);
    if (!trace) raise_error(trace.error());
    traces.append(loads(runtime::format_trace(*trace, extra)));
  }
  if (!found) raise_error(make_error("no record with id '" + id.cast<std::string>() + "'", "id"));
  return traces;
}

}  // namespace

void bind_modules(py::module_& m) {
  py::class_<runtime::SceneRegion>(m, "SceneRegion")
      .def_readonly("box", &runtime::SceneRegion::box)
      .def_readonly("category", &runtime::SceneRegion::category);
  py::class_<runtime::Scene>(m, "Scene", "What modules know of a dialogue's scene: id, image (a path), width, height, regions.")
      .def_readonly("id", &runtime::Scene::id)
      .def_readonly("image", &runtime::Scene::image)
      .def_property_readonly("width", [](const runtime::Scene& s) { return s.size.width; })
      .def_property_readonly("height", [](const runtime::Scene& s) { return s.size.height; })
      .def_readonly("regions", &runtime::Scene::regions);
  py::class_<runtime::Turn>(m, "Turn")
      .def_readonly("question", &runtime::Turn::question)
      .def_readonly("answer", &runtime::Turn::answer);
  py::class_<runtime::Dialogue>(m, "Dialogue", "D = {utterance, turns [(question, answer), ...]}.")
      .def_readonly("utterance", &runtime::Dialogue::utterance)
      .def_readonly("turns", &runtime::Dialogue::turns);

  m.def("serve", &serve, py::arg("modules"), py::arg("name") = py::none(),
        "Serves the object's propose/score/ask/interpret over the process protocol (runtime/PROTOCOL.md) on "
        "stdin/stdout until shutdown; `imdial run --modules process:...` and `imdial module-check` talk to it.");
  const runtime::DialogueOptions d;
  m.def("run", [](const py::handle& records, const py::object& modules, const py::handle& dataset, const std::string& user,
                  bool oracle_hint, const std::string& method, int rounds, double lambda, const std::string& strategy,
                  std::uint64_t seed, std::optional<double> merge_iou, const std::string& iou, std::optional<double> stop_at,
                  const std::string& label, const py::handle& image_root, const py::handle& id) {
    runtime::DialogueOptions o;
    o.method = value_or_raise(runtime::parse_method(method));
    o.rounds = rounds;
    o.lambda = lambda;
    o.strategy = value_or_raise(runtime::parse_strategy(strategy));
    o.seed = seed;
    o.merge_iou = merge_iou;
    o.iou = value_or_raise(eval::parse_iou_arithmetic(iou));
    o.stop_at = stop_at;
    o.label = label;
    return run(records, modules, dataset, user, oracle_hint, o, image_root, id);
  }, py::arg("records"), py::kw_only(), py::arg("modules"), py::arg("dataset") = py::none(), py::arg("user") = "oracle",
        py::arg("oracle_hint") = false, py::arg("method") = std::string(runtime::to_string(d.method)),
        py::arg("rounds") = d.rounds, py::arg("lambda_") = d.lambda,
        py::arg("strategy") = std::string(runtime::to_string(d.strategy)), py::arg("seed") = d.seed,
        py::arg("merge_iou") = d.merge_iou, py::arg("iou") = std::string(eval::to_string(d.iou)),
        py::arg("stop_at") = d.stop_at, py::arg("label") = d.label, py::arg("image_root") = py::none(),
        py::arg("id") = py::none(),
        "Algorithm 1 (or an ablation: method) in process with Python modules and a simulated user; one trace dict "
        "per dialogue, as the lines `imdial run` writes.");
}

}  // namespace imdial::python
