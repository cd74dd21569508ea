// The extension module motionkit._motionkit (pybind11): the library's errors as Python
// exceptions, and the bindings of io.cpp and analysis.cpp. The public API is the pure-Python
// package around it (python/motionkit/__init__.py).

#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "motionkit/core/error.hpp"

namespace py = pybind11;

namespace {

// A new exception class `motionkit.<name>` with `bases` (a type or a tuple of types). The
// module keeps a reference, and the returned one lives as long as the process (the
// translator below may run until the interpreter ends).
PyObject* new_exception(py::module_& m, const char* name, const char* doc, PyObject* bases) {
  const std::string qualified = std::string("motionkit.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.attr(name) = py::handle(type);
  return type;
}

}  // namespace

PYBIND11_MODULE(_motionkit, m) {
  m.doc() = "motionkit's C++ library (libanalysis); use the package `motionkit`, not this module.";
  m.attr("__version__") = MOTIONKIT_VERSION;

  static PyObject* error = new_exception(m, "Error", "A motionkit error (the C++ motionkit::Error).", PyExc_Exception);
  const py::tuple input_bases = py::make_tuple(py::handle(error), py::handle(PyExc_ValueError));
  static PyObject* input_error = new_exception(
      m, "InputError", "Bad input data: a file, a trial or an array breaks a rule (the message names it).",
      input_bases.ptr());
  static PyObject* option_error = new_exception(
      m, "OptionError", "An option outside its rule (the message names the option, the value and the rule).",
      input_bases.ptr());
  const py::tuple io_bases = py::make_tuple(py::handle(error), py::handle(PyExc_OSError));
  static PyObject* io_error =
      new_exception(m, "IoError", "A file could not be read or written (the message names it and the OS error).",
                    io_bases.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const motionkit::InputError& e) {
      PyErr_SetString(input_error, e.what());
    } catch (const motionkit::OptionError& e) {
      PyErr_SetString(option_error, e.what());
    } catch (const motionkit::IoError& e) {
      PyErr_SetString(io_error, e.what());
    } catch (const motionkit::Error& e) {
      PyErr_SetString(error, e.what());
    }
  });

  motionkit::python::bind_io(m);
  motionkit::python::bind_analysis(m);
}
