#pragma once
// Shared conversions of the Python module: JSON <-> Python objects, "a path or a dict" inputs,
// numbers-or-grid-strings, and the bind functions of each layer.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "core/json_reader.h"
#include "core/units.h"

namespace tagforge::py {

namespace pyb = pybind11;

// A JSON document given from Python: a path to a JSON file (str or os.PathLike), a dict, or a
// JSON string starting with '{'. file names the source in error messages ("<dict>" for dicts).
struct JsonInput {
  Json json;
  std::string file;
  bool from_file = false;
};
JsonInput jsonInput(const pyb::handle& obj, const std::string& dictName = "<dict>");

// Python object (dict/list/str/number/bool/None) -> Json, through the standard json module.
Json toJson(const pyb::handle& obj);
// Json -> Python object (dict, list, ...).
pyb::object fromJson(const Json& j);

// True for a str whose first non-blank character is '{' (JSON text rather than a path).
bool isJsonText(const pyb::handle& obj);
// True for str and os.PathLike.
bool isPathLike(const pyb::handle& obj);
std::string pathString(const pyb::handle& obj);

// A list of values: a number, a sequence of numbers (already in the unit the caller names) or a
// CLI grid string ("79GHz", "0:90:1", "76GHz:81GHz:1GHz") parsed like the CLI (bare angles are
// degrees). Numbers are multiplied by numberScale (e.g. degrees -> rad). name is the keyword
// argument, used as the "file" of an InputError.
std::vector<double> valueList(const pyb::handle& obj, Quantity q, double numberScale, const std::string& name);

void bindGeometry(pyb::module_& m);
void bindEm(pyb::module_& m);
void bindDesign(pyb::module_& m);
void bindReadout(pyb::module_& m);

}  // namespace tagforge::py
