// The tagforge Python module (docs/python.md): meshes from specs, RCS maps, designs, design-rule
// checks and the three readouts, on the same library code as the CLI.
// Errors: tagforge::InputError -> tagforge.InputError (a ValueError) with the CLI's message
// "FILE: /json/pointer: message" and the attributes file, pointer, message;
// tagforge::InternalError -> RuntimeError.
#include "core/error.h"
#include "python/convert.h"
#include "tagforge/version.h"

namespace pyb = pybind11;

PYBIND11_MODULE(tagforge, m) {
  m.doc() = "tagforge: design passive radar tags and prove they work (Python bindings of the C++ library)";
  m.attr("__version__") = tagforge::kVersion;

  // The exception class lives as long as the process: never destroyed, so no Python object is
  // released after the interpreter has finalized.
  static auto& inputError = *new pyb::exception<tagforge::InputError>(m, "InputError", PyExc_ValueError);
  inputError.doc() = "Bad user input (spec, requirements, scenario, argument): str(e) is the CLI's message";
  pyb::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const tagforge::InputError& e) {
      pyb::object inst = pyb::handle(inputError.ptr())(e.what());
      inst.attr("file") = e.file();
      inst.attr("pointer") = e.pointer();
      inst.attr("message") = e.message();
      PyErr_SetObject(inputError.ptr(), inst.ptr());
    } catch (const tagforge::InternalError& e) {
      PyErr_SetString(PyExc_RuntimeError, (std::string("internal error: ") + e.what()).c_str());
    }
  });

  // For the test of the mapping above: a broken internal invariant, as TF_CHECK reports it.
  m.def(
      "_internal_error_for_tests", [](int a, int b) { TF_CHECK_EQ(a, b); }, pyb::arg("a"), pyb::arg("b"),
      "Raises RuntimeError (a failed TF_CHECK_EQ) unless a == b; used by tests/python");

  tagforge::py::bindGeometry(m);
  tagforge::py::bindEm(m);
  tagforge::py::bindDesign(m);
  tagforge::py::bindReadout(m);
}
