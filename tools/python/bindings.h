// What the parts of the Python module `imdial._imdial` share: raising imdial.Error from an
// imdial::Error, and the conversions every part takes (paths, boxes given as 4 numbers, records
// given as a file or a list).
#pragma once

#include <pybind11/pybind11.h>

#include <filesystem>
#include <string>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/formats/record.h"

// The list fields of a record are live Python lists (rec.regions[0].box.x1 = 3 changes the
// record), in every part of the module: an opaque type must be declared the same in each.
PYBIND11_MAKE_OPAQUE(std::vector<imdial::Region>);
PYBIND11_MAKE_OPAQUE(std::vector<imdial::Round>);
PYBIND11_MAKE_OPAQUE(std::vector<int>);

namespace imdial::python {

namespace py = pybind11;

// Raises imdial.Error (a ValueError) carrying file, line, offset, field and message of `first`,
// and every error's line in `errors` (the first included). Never returns.
[[noreturn]] void raise_errors(const std::vector<Error>& errors, const std::string& summary = {});
[[noreturn]] inline void raise_error(const Error& error) { raise_errors({error}); }

template <class T>
T value_or_raise(Result<T>&& r) {
  if (!r) raise_error(r.error());
  return std::move(r).value();
}
inline void ok_or_raise(const Status& s) {
  if (!s) raise_error(s.error());
}

// str or os.PathLike -> path (os.fspath).
std::filesystem::path to_path(const py::handle& path);
bool is_path(const py::handle& object);

// A Box, or any sequence of four numbers [x1, y1, x2, y2].
Box to_box(const py::handle& object, const char* what = "box");
std::vector<Box> to_boxes(const py::handle& sequence, const char* what = "boxes");

// The records `source` stands for, and the dataset file their relative paths resolve against:
// a path is read (errors raised); a list of Record is copied, and `dataset` (may be empty: the
// current folder) is where its paths resolve.
struct Records {
  std::vector<Record> records;
  std::filesystem::path file;  // the dataset file (or a name for messages)
  std::vector<std::int64_t> lines;
};
Records to_records(const py::handle& source, const py::handle& dataset);

void bind_records(py::module_& m);
void bind_operations(py::module_& m);
void bind_modules(py::module_& m);

}  // namespace imdial::python
