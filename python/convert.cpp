#include "python/convert.h"

#include <cmath>

#include "core/error.h"

namespace tagforge::py {

bool isJsonText(const pyb::handle& obj) {
  if (!pyb::isinstance<pyb::str>(obj)) return false;
  const std::string s = obj.cast<std::string>();
  const size_t first = s.find_first_not_of(" \t\r\n");
  return first != std::string::npos && s[first] == '{';
}

bool isPathLike(const pyb::handle& obj) {
  if (pyb::isinstance<pyb::str>(obj)) return true;
  return pyb::hasattr(obj, "__fspath__");
}

std::string pathString(const pyb::handle& obj) {
  return pyb::str(pyb::module_::import("os").attr("fspath")(obj)).cast<std::string>();
}

Json toJson(const pyb::handle& obj) {
  // The json module knows every Python container; numpy scalars and arrays go through tolist().
  pyb::object dflt = pyb::cpp_function([](const pyb::object& o) -> pyb::object {
    if (pyb::hasattr(o, "tolist")) return o.attr("tolist")();
    throw pyb::type_error("tagforge: cannot convert " + pyb::repr(o).cast<std::string>() + " to JSON");
  });
  const std::string text = pyb::module_::import("json").attr("dumps")(obj, pyb::arg("default") = dflt).cast<std::string>();
  return Json::parse(text);
}

pyb::object fromJson(const Json& j) { return pyb::module_::import("json").attr("loads")(j.dump()); }

JsonInput jsonInput(const pyb::handle& obj, const std::string& dictName) {
  JsonInput in;
  if (isJsonText(obj)) {
    in.file = dictName;
    try {
      in.json = Json::parse(obj.cast<std::string>());
    } catch (const Json::parse_error& e) {
      throw InputError(dictName, "", std::string("not valid JSON: ") + e.what());
    }
    return in;
  }
  if (isPathLike(obj)) {
    in.file = pathString(obj);
    in.json = loadJsonFile(in.file);
    in.from_file = true;
    return in;
  }
  if (!pyb::isinstance<pyb::dict>(obj))
    throw pyb::type_error("tagforge: expected a JSON file path, a dict or a JSON string, got " +
                          pyb::repr(pyb::type::of(obj)).cast<std::string>());
  in.file = dictName;
  in.json = toJson(obj);
  return in;
}

std::vector<double> valueList(const pyb::handle& obj, Quantity q, double numberScale, const std::string& name) {
  if (pyb::isinstance<pyb::str>(obj)) {
    try {
      return parseValueList(obj.cast<std::string>(), q);
    } catch (const std::invalid_argument& e) {
      throw InputError(name, "", e.what());
    }
  }
  std::vector<double> out;
  auto push = [&](const pyb::handle& v) {
    double x;
    try {
      x = pyb::float_(pyb::reinterpret_borrow<pyb::object>(v)).cast<double>();
    } catch (const pyb::error_already_set&) {
      throw InputError(name, "", "expected numbers, got " + pyb::repr(v).cast<std::string>());
    }
    // NaN or inf is refused here as the CLI refuses it (not -300 dBsm, not an internal error).
    if (!std::isfinite(x))
      throw InputError(name, "/" + std::to_string(out.size()), "element " + std::to_string(out.size()) + " is not finite (" +
                                                                   pyb::repr(v).cast<std::string>() + ")");
    out.push_back(x * numberScale);
  };
  if (pyb::isinstance<pyb::float_>(obj) || pyb::isinstance<pyb::int_>(obj) || !pyb::hasattr(obj, "__iter__")) {
    push(obj);
  } else {
    for (const pyb::handle v : obj) push(v);
  }
  if (out.empty()) throw InputError(name, "", "needs at least one value");
  return out;
}

}  // namespace tagforge::py
