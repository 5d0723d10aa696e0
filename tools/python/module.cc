// The Python module's native part, imdial._imdial; the package imdial/ (tools/python/imdial) is
// its public face (README "Python").
#include "bindings.h"

PYBIND11_MODULE(_imdial, m) {
  m.doc() = "imdial's libraries for Python: IM-Dial records, boxes, validation, training examples, eval, modules.";
  imdial::python::bind_records(m);
  imdial::python::bind_operations(m);
  imdial::python::bind_modules(m);
}
