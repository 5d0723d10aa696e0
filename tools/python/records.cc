// imdial._imdial, part one: the error type, Box and its geometry, quantisation, the IM-Dial
// records and their reader and writer, and image decoding.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl_bind.h>

#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bindings.h"
#include "imdial/eval/score.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/imdial_reader.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/quantize.h"

namespace imdial::python {
namespace {

py::object& error_type() {
  static py::object type;  // set once by bind_records, kept for the interpreter's life
  return type;
}

template <class T>
T parsed(Result<T>&& r, const char* field) {
  if (!r) {
    Error e = r.error();
    if (e.field.empty()) e.field = field;
    raise_error(e);
  }
  return std::move(r).value();
}

Size to_size(const py::handle& size) {
  auto seq = py::reinterpret_borrow<py::sequence>(size);
  if (!py::isinstance<py::sequence>(size) || py::len(seq) != 2)
    raise_error(make_error("an image size is (width, height)", "size"));
  return {seq[0].cast<int>(), seq[1].cast<int>()};
}

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }
std::string json_dumps(const py::handle& object) {
  return py::module_::import("json").attr("dumps")(object, py::arg("allow_nan") = false).cast<std::string>();
}

py::object source_view(const Record& r) {
  py::dict d;
  for (const auto& [k, v] : r.source) std::visit([&](const auto& x) { d[py::str(k)] = py::cast(x); }, v);
  // Read-only: a changed copy that silently goes nowhere would surprise; assign a dict instead.
  return py::module_::import("types").attr("MappingProxyType")(d);
}

void set_source(Record& r, const py::dict& d) {
  r.source.clear();
  for (auto [k, v] : d) {
    const std::string key = py::str(k);
    if (py::isinstance<py::bool_>(v)) r.source.emplace_back(key, v.cast<bool>());
    else if (py::isinstance<py::int_>(v)) r.source.emplace_back(key, v.cast<std::int64_t>());
    else if (py::isinstance<py::str>(v)) r.source.emplace_back(key, v.cast<std::string>());
    else raise_error(make_error("a source value is a str, an int or a bool", "source." + key));
  }
}

// The image as numpy uint8 rows, height x width x 3, RGB, EXIF orientation applied (as
// browsers and Label Studio show it, and as the box coordinates refer to it).
py::array_t<std::uint8_t> read_image(const py::handle& path_object) {
  const std::filesystem::path path = to_path(path_object);
  cv::Mat bgr;
  std::optional<Error> error;
  {
    py::gil_scoped_release release;  // decoding is the slow part; other threads may run
    auto bytes = read_input(path, "an image file");
    if (!bytes) {
      error = bytes.error();
    } else {
      try {
        bgr = image_codecs::imdecode(cv::Mat(1, static_cast<int>(bytes->size()), CV_8UC1, bytes->data()),
                                     cv::IMREAD_COLOR);
      } catch (const cv::Exception&) {
        bgr.release();
      }
    }
  }
  if (error) raise_error(*error);
  if (bgr.empty()) raise_error(file_error(path.string(), "cannot decode image (not a PNG/JPEG file, or corrupt)"));
  py::array_t<std::uint8_t> out({bgr.rows, bgr.cols, 3});
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.mutable_data());
  {
    py::gil_scoped_release release;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  }
  return out;
}

// The records go into the list as the reader hands them over (in file order, on this thread),
// while its workers parse the next blocks: making the Python objects overlaps the parsing.
py::list read_records(const py::handle& path_object, bool check_references, bool unique_ids) {
  const std::filesystem::path path = to_path(path_object);
  ReadOptions options;
  options.check_references = check_references;
  options.check_unique_ids = unique_ids;
  py::list records;
  ImdialReader reader(options);
  const Status s = reader.read(path, [&](Record&& r, std::int64_t) {
    records.append(py::cast(std::move(r), py::return_value_policy::move));
  });
  std::vector<Error> errors = reader.take_errors();
  if (!s) errors.push_back(s.error());
  if (!errors.empty()) raise_errors(errors);
  return records;
}

eval::IouArithmetic arithmetic_of(const std::string& text) { return parsed(eval::parse_iou_arithmetic(text), "arithmetic"); }

void bind_box(py::module_& m) {
  py::class_<Box>(m, "Box", "An axis-aligned box [x1, y1, x2, y2] in pixels (formats/box.h).")
      .def(py::init<>())
      .def(py::init([](double x1, double y1, double x2, double y2) { return Box{x1, y1, x2, y2}; }), py::arg("x1"),
           py::arg("y1"), py::arg("x2"), py::arg("y2"))
      .def(py::init([](const py::sequence& s) { return to_box(s); }), py::arg("corners"))
      .def_readwrite("x1", &Box::x1)
      .def_readwrite("y1", &Box::y1)
      .def_readwrite("x2", &Box::x2)
      .def_readwrite("y2", &Box::y2)
      .def_property_readonly("width", &Box::width)
      .def_property_readonly("height", &Box::height)
      .def_property_readonly("area", &Box::area)
      .def("to_list", [](const Box& b) { return std::vector<double>{b.x1, b.y1, b.x2, b.y2}; })
      .def("__len__", [](const Box&) { return 4; })
      .def("__getitem__",
           [](const Box& b, int i) {
             if (i < 0) i += 4;
             if (i < 0 || i > 3) throw py::index_error("a box has 4 corners coordinates (0..3)");
             return b.corners()[static_cast<std::size_t>(i)];
           })
      .def("__iter__", [](const Box& b) { return py::iter(py::make_tuple(b.x1, b.y1, b.x2, b.y2)); })
      .def("__eq__", [](const Box& a, const py::object& b) {
        try {
          return a == to_box(b);
        } catch (const py::error_already_set&) {
          return false;
        }
      })
      .def("__hash__", [](const Box& b) { return py::hash(py::make_tuple(b.x1, b.y1, b.x2, b.y2)); })
      .def("__repr__", [](const Box& b) { return "Box(" + to_string(b) + ")"; })
      .def(py::pickle([](const Box& b) { return py::make_tuple(b.x1, b.y1, b.x2, b.y2); },
                      [](const py::tuple& t) { return to_box(t); }));
  py::implicitly_convertible<py::list, Box>();
  py::implicitly_convertible<py::tuple, Box>();

  m.def("iou", [](const py::handle& a, const py::handle& b, const std::string& arithmetic) {
    return eval::scored_overlap(to_box(a, "a"), to_box(b, "b"), arithmetic_of(arithmetic)).iou;
  }, py::arg("a"), py::arg("b"), py::arg("arithmetic") = std::string(eval::to_string(eval::kDefaultIouArithmetic)),
        "IoU as the hit rule computes it: the reference's float32 arithmetic by default, or \"double\".");
  m.def("is_hit", [](const py::handle& prediction, const py::handle& target, double tau, const std::string& rule,
                     const std::string& arithmetic) {
    return eval::is_hit(to_box(prediction, "prediction"), to_box(target, "target"), tau,
                        parsed(eval::parse_hit_rule(rule), "rule"), arithmetic_of(arithmetic));
  }, py::arg("prediction"), py::arg("target"), py::arg("tau") = 0.5,
        py::arg("rule") = std::string(eval::to_string(eval::HitRule::kReference)),
        py::arg("arithmetic") = std::string(eval::to_string(eval::kDefaultIouArithmetic)),
        "The hit rule of imdial eval (eval/score.h): rule \"reference\" (IoU >= tau and a positive overlap) or \"paper\" (IoU > tau).");

  m.def("quantize", [](const py::handle& box, const py::handle& size, int bins, const std::string& mode, bool tokens) -> py::object {
    Quantizer q{bins, parsed(parse_quant_mode(mode), "mode")};
    ok_or_raise(q.check());
    const Box b = to_box(box);
    const Size s = to_size(size);
    if (auto fault = box_fault(b, s)) raise_error(make_error(describe_box_fault(b, *fault), "box"));
    if (tokens) return py::str(q.to_tokens(b, s));
    const auto k = q.to_bins(b, s);
    return py::make_tuple(k[0], k[1], k[2], k[3]);
  }, py::arg("box"), py::arg("size"), py::arg("bins") = Quantizer{}.bins, py::arg("mode") = std::string(to_string(Quantizer{}.mode)),
        py::arg("tokens") = false,
        "Box -> 4 location bins (or \"<bin_k> ...\" tokens with tokens=True), as `imdial quantize`; a box outside the image or inverted is an error.");
  m.def("dequantize", [](const py::handle& bins_or_tokens, const py::handle& size, int bins) {
    Quantizer q;
    q.bins = bins;
    ok_or_raise(q.check());
    std::array<int, 4> k{};
    if (py::isinstance<py::str>(bins_or_tokens)) {
      k = parsed(parse_bin_tokens(bins_or_tokens.cast<std::string>(), bins), "tokens");
    } else {
      std::vector<int> seq;  // (std::vector<int> is the opaque IndexList here: read the numbers one by one)
      for (const py::handle& k : py::reinterpret_borrow<py::iterable>(bins_or_tokens)) seq.push_back(k.cast<int>());
      if (seq.size() != 4) raise_error(make_error("4 bins, not " + std::to_string(seq.size()), "bins"));
      for (std::size_t i = 0; i < 4; ++i) {
        if (seq[i] < 0 || seq[i] >= bins) raise_error(make_error("bin " + std::to_string(seq[i]) + " is not in 0.." + std::to_string(bins - 1), "bins"));
        k[i] = seq[i];
      }
    }
    return q.from_bins(k, to_size(size));
  }, py::arg("bins_or_tokens"), py::arg("size"), py::arg("bins") = Quantizer{}.bins,
        "4 bins (or their tokens) -> the Box, as `imdial dequantize`.");
}

void bind_record_types(py::module_& m) {
  py::bind_vector<std::vector<int>>(m, "IndexList");
  py::implicitly_convertible<py::list, std::vector<int>>();
  py::class_<ImageRef>(m, "ImageRef")
      .def(py::init<>())
      .def_readwrite("file", &ImageRef::file)
      .def_readwrite("width", &ImageRef::width)
      .def_readwrite("height", &ImageRef::height)
      .def_readwrite("sha256", &ImageRef::sha256)
      .def("__eq__", [](const ImageRef& a, const ImageRef& b) { return a == b; });
  py::class_<Intrinsics>(m, "Intrinsics")
      .def(py::init<>())
      .def_readwrite("fx", &Intrinsics::fx)
      .def_readwrite("fy", &Intrinsics::fy)
      .def_readwrite("cx", &Intrinsics::cx)
      .def_readwrite("cy", &Intrinsics::cy);
  py::class_<CloudRef>(m, "CloudRef")
      .def(py::init<>())
      .def_readwrite("file", &CloudRef::file)
      .def_property("format", [](const CloudRef& c) { return std::string(to_string(c.format)); },
                    [](CloudRef& c, const std::string& f) { c.format = parsed(parse_cloud_format(f), "cloud.format"); })
      .def_readwrite("intrinsics", &CloudRef::intrinsics)
      .def_readwrite("depth_scale", &CloudRef::depth_scale);
  py::class_<Region>(m, "Region")
      .def(py::init<>())
      .def(py::init([](const py::handle& box, std::string category) { return Region{to_box(box), std::move(category), {}}; }),
           py::arg("box"), py::arg("category") = "")
      .def_readwrite("box", &Region::box)
      .def_readwrite("category", &Region::category)
      .def_property("bins", [](const Region& r) -> py::object {
        if (!r.bins) return py::none();
        return py::make_tuple((*r.bins)[0], (*r.bins)[1], (*r.bins)[2], (*r.bins)[3]);
      }, [](Region& r, std::optional<std::array<int, 4>> bins) { r.bins = bins; })
      .def("__eq__", [](const Region& a, const Region& b) { return a == b; })
      .def("__repr__", [](const Region& r) { return "Region(" + to_string(r.box) + ", '" + r.category + "')"; });
  py::bind_vector<std::vector<Region>>(m, "RegionList");
  py::class_<Round>(m, "Round")
      .def(py::init<>())
      .def_readwrite("ask", &Round::ask)
      .def_readwrite("question", &Round::question)
      .def_readwrite("answer", &Round::answer)
      .def_readwrite("candidates", &Round::candidates)
      .def("__eq__", [](const Round& a, const Round& b) { return a == b; });
  py::bind_vector<std::vector<Round>>(m, "RoundList");
  py::class_<QuantInfo>(m, "QuantInfo")
      .def(py::init<>())
      .def_readwrite("bins", &QuantInfo::bins)
      .def_readwrite("mode", &QuantInfo::mode);
  py::class_<Record>(m, "Record", "One IM-Dial v1 dialogue (formats/IMDIAL.md). Lists are live: rec.regions[0].box.x1 = 3 changes the record.")
      .def(py::init<>())
      .def_readwrite("id", &Record::id)
      .def_property("split", [](const Record& r) { return std::string(to_string(r.split)); },
                    [](Record& r, const std::string& s) { r.split = parsed(parse_split(s), "split"); })
      .def_readwrite("image", &Record::image)
      .def_readwrite("cloud", &Record::cloud)
      .def_readwrite("regions", &Record::regions)
      .def_readwrite("utterance", &Record::utterance)
      .def_readwrite("candidates", &Record::candidates)
      .def_readwrite("rounds", &Record::rounds)
      .def_readwrite("target", &Record::target)
      .def_readwrite("quant", &Record::quant)
      .def_property("source", &source_view, &set_source)
      .def_property_readonly("final_candidates", [](const Record& r) { return std::vector<int>(r.final_candidates()); })
      .def("to_dict", [](const Record& r) { return json_loads(format_imdial_record(r)); },
           "The record as the JSON object of its IM-Dial line.")
      .def_static("from_dict", [](const py::handle& d) {
        return parsed(parse_imdial_record(json_dumps(d)), "record");
      }, py::arg("d"), "A record from the JSON object of an IM-Dial line (checked as the reader checks a line).")
      .def("__eq__", [](const Record& a, const Record& b) { return a == b; })
      .def("__repr__", [](const Record& r) { return "Record('" + r.id + "', " + std::string(to_string(r.split)) + ", " + std::to_string(r.regions.size()) + " regions)"; })
      .def(py::pickle([](const Record& r) { return format_imdial_record(r); },
                      [](const std::string& line) { return parsed(parse_imdial_record(line), "record"); }));
}

}  // namespace

[[noreturn]] void raise_errors(const std::vector<Error>& errors, const std::string& summary) {
  const Error first = errors.empty() ? make_error(summary) : errors.front();
  std::string message = summary.empty() ? first.str() : summary + ": " + first.str();
  if (errors.size() > 1) message += " (and " + std::to_string(errors.size() - 1) + " more: see .errors)";
  py::object e = error_type()(message);
  e.attr("file") = first.file;
  e.attr("line") = first.line;
  e.attr("offset") = first.offset;
  e.attr("field") = first.field;
  e.attr("message") = first.message;
  py::list all;
  for (const Error& x : errors) all.append(x.str());
  e.attr("errors") = all;
  PyErr_SetObject(error_type().ptr(), e.ptr());
  throw py::error_already_set();
}

std::filesystem::path to_path(const py::handle& path) {
  return std::filesystem::path(py::module_::import("os").attr("fspath")(path).cast<std::string>());
}

bool is_path(const py::handle& object) {
  return py::isinstance<py::str>(object) || py::hasattr(object, "__fspath__");
}

Box to_box(const py::handle& object, const char* what) {
  if (py::isinstance<Box>(object)) return object.cast<Box>();
  if (!py::isinstance<py::sequence>(object) || py::isinstance<py::str>(object) || py::len(object) != 4)
    raise_error(make_error("a box is a Box or 4 numbers [x1, y1, x2, y2], not " + py::repr(object).cast<std::string>(), what));
  auto s = py::reinterpret_borrow<py::sequence>(object);
  Box b{s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>(), s[3].cast<double>()};
  for (double v : b.corners())
    if (!std::isfinite(v)) raise_error(make_error("coordinate " + std::to_string(v) + " is not a finite number", what));
  return b;
}

std::vector<Box> to_boxes(const py::handle& sequence, const char* what) {
  std::vector<Box> out;
  for (const py::handle& b : py::reinterpret_borrow<py::iterable>(sequence)) out.push_back(to_box(b, what));
  return out;
}

Records to_records(const py::handle& source, const py::handle& dataset) {
  Records out;
  if (is_path(source)) {
    out.file = to_path(source);
    ReadOptions options;
    ImdialReader reader(options);
    const Status s = reader.read(out.file, [&](Record&& r, std::int64_t line) {
      out.records.push_back(std::move(r));
      out.lines.push_back(line);
    });
    std::vector<Error> errors = reader.take_errors();
    if (!s) errors.push_back(s.error());
    if (!errors.empty()) raise_errors(errors);
    return out;
  }
  out.file = dataset.is_none() ? std::filesystem::path("<records>") : to_path(dataset);
  std::int64_t line = 0;
  for (const py::handle& r : py::reinterpret_borrow<py::iterable>(source)) {
    if (!py::isinstance<Record>(r)) raise_error(make_error("records are imdial.Record objects (imdial.read gives them), not " + py::repr(py::type::of(r)).cast<std::string>(), "records"));
    out.records.push_back(r.cast<Record>());
    out.lines.push_back(++line);
  }
  return out;
}

void bind_records(py::module_& m) {
  error_type() = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("imdial.Error",
                                "Bad input: a file, line (or byte offset) and field with the message, as the CLI prints it. "
                                "Attributes: file, line, offset, field, message, errors (every error's line).",
                                PyExc_ValueError, nullptr));
  m.attr("Error") = error_type();
  bind_box(m);
  bind_record_types(m);
  m.def("read", &read_records, py::arg("path"), py::arg("check_references") = ReadOptions{}.check_references,
        py::arg("unique_ids") = ReadOptions{}.check_unique_ids,
        "Every record of an IM-Dial file (the CLI's reader). Bad lines raise imdial.Error naming the first; .errors lists all.");
  m.def("write", [](const py::handle& path, const std::vector<Record>& records) {
    // Only what the reader takes back: each record through the reader's checks, ids unique.
    std::vector<Error> errors;
    std::set<std::string> ids;
    for (std::size_t i = 0; i < records.size(); ++i) {
      const std::string where = "records[" + std::to_string(i) + "]";
      if (auto back = parse_imdial_record(format_imdial_record(records[i])); !back) {
        Error e = back.error();
        e.field = where + (e.field.empty() ? "" : "." + e.field);
        errors.push_back(std::move(e));
      } else if (!ids.insert(records[i].id).second) {
        errors.push_back(make_error("duplicate record id '" + records[i].id + "'", where + ".id"));
      }
    }
    if (!errors.empty()) raise_errors(errors, "nothing written");
    ok_or_raise(write_imdial_file(to_path(path), records));
  }, py::arg("path"), py::arg("records"),
        "Writes records as an IM-Dial file (canonical, atomic); records the reader would refuse are an error, nothing written.");
  m.def("loads", [](const std::string& line) { return parsed(parse_imdial_record(line), "record"); }, py::arg("line"),
        "One IM-Dial line -> Record.");
  m.def("dumps", &format_imdial_record, py::arg("record"), "Record -> its canonical IM-Dial line (no newline).");
  m.def("read_image", &read_image, py::arg("path"),
        "The image's pixels: numpy uint8, height x width x 3, RGB, EXIF orientation applied (decoded by OpenCV).");
}

}  // namespace imdial::python
