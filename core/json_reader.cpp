#include "core/json_reader.h"

#include <cmath>
#include <set>
#include <vector>
#include <fstream>
#include <sstream>

namespace tagforge {

std::string jsonPointerChild(const std::string& pointer, const std::string& key) {
  std::string esc;
  for (char c : key) {
    if (c == '~') esc += "~0";
    else if (c == '/') esc += "~1";
    else esc += c;
  }
  return pointer + "/" + esc;
}

std::string jsonPointerChild(const std::string& pointer, size_t index) {
  return pointer + "/" + std::to_string(index);
}

std::string jsonTypeName(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "a number";
    case Json::value_t::string: return "a string";
    case Json::value_t::array: return "an array";
    case Json::value_t::object: return "an object";
    default: return "an unsupported value";
  }
}

Json loadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(path, "", "file is empty; expected a JSON object");
  // Duplicate keys are refused like unknown keys (nlohmann keeps the last one silently), with
  // the JSON pointer of the second occurrence.
  struct Frame {
    bool object = false;
    std::set<std::string> keys;
    std::string key;
    long index = -1;
  };
  std::vector<Frame> stack;
  auto where = [&stack](const std::string& last) {
    std::string ptr;
    for (size_t i = 0; i + 1 < stack.size(); ++i)
      ptr = stack[i].object ? jsonPointerChild(ptr, stack[i].key) : jsonPointerChild(ptr, static_cast<size_t>(stack[i].index));
    return jsonPointerChild(ptr, last);
  };
  const Json::parser_callback_t noDuplicates = [&](int, Json::parse_event_t ev, Json& parsed) {
    using E = Json::parse_event_t;
    switch (ev) {
      case E::object_start:
      case E::array_start:
        if (!stack.empty() && !stack.back().object) ++stack.back().index;
        stack.push_back(Frame{ev == E::object_start, {}, {}, -1});
        break;
      case E::object_end:
      case E::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case E::key: {
        const std::string k = parsed.get<std::string>();
        if (!stack.back().keys.insert(k).second)
          throw InputError(path, where(k), "duplicate key '" + k + "' (each key may appear once in an object)");
        stack.back().key = k;
        break;
      }
      case E::value:
        if (!stack.empty() && !stack.back().object) ++stack.back().index;
        break;
    }
    return true;
  };
  try {
    return Json::parse(text, noDuplicates);
  } catch (const Json::parse_error& e) {
    throw InputError(path, "", std::string("invalid JSON at byte ") + std::to_string(e.byte) +
                                   ": " + e.what());
  } catch (const Json::exception& e) {  // e.g. out_of_range 406: a number such as 1e999 overflows
    throw InputError(path, "", std::string("invalid JSON: ") + e.what());
  }
}

namespace {
std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}
}  // namespace

bool Bounds::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (loOpen ? !(v > lo) : !(v >= lo)) return false;
  if (hiOpen ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Bounds::describe(Quantity q) const {
  const bool angle = q == Quantity::Angle;
  auto show = [&](double v) {
    return angle ? fmt(radToDeg(v)) + " deg" : fmt(v) + (siUnit(q)[0] ? std::string(" ") + siUnit(q) : "");
  };
  const bool hasLo = std::isfinite(lo), hasHi = std::isfinite(hi);
  if (hasLo && hasHi)
    return std::string("in ") + (loOpen ? "(" : "[") + show(lo) + ", " + show(hi) + (hiOpen ? ")" : "]");
  if (hasLo) return std::string(loOpen ? "> " : ">= ") + show(lo);
  if (hasHi) return std::string(hiOpen ? "< " : "<= ") + show(hi);
  return "finite";
}

ObjectReader::ObjectReader(const Json& j, std::string file, std::string pointer)
    : j_(j), file_(std::move(file)), pointer_(std::move(pointer)) {
  if (!j_.is_object())
    throw InputError(file_, pointer_.empty() ? "/" : pointer_,
                     "expected an object, got " + jsonTypeName(j_));
}

bool ObjectReader::has(const std::string& key) const { return j_.contains(key); }
void ObjectReader::consume(const std::string& key) { used_.insert(key); }

void ObjectReader::fail(const std::string& key, const std::string& message) const {
  throw InputError(file_, pointer(key), message);
}
void ObjectReader::failHere(const std::string& message) const {
  throw InputError(file_, pointer_.empty() ? "/" : pointer_, message);
}

const Json& ObjectReader::raw(const std::string& key) {
  used_.insert(key);
  auto it = j_.find(key);
  if (it == j_.end()) fail(key, "missing required field");
  return *it;
}

const Json* ObjectReader::rawOptional(const std::string& key) {
  used_.insert(key);
  auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

double ObjectReader::quantityValue(const Json& v, Quantity q, const std::string& file,
                                   const std::string& pointer, Bounds b) {
  double si = 0.0;
  if (v.is_number()) {
    si = bareToSi(v.get<double>(), q);
  } else if (v.is_string()) {
    try {
      si = parseQuantity(v.get<std::string>(), q);
    } catch (const std::invalid_argument& e) {
      throw InputError(file, pointer, e.what());
    }
  } else {
    throw InputError(file, pointer,
                     std::string("expected a ") + quantityName(q) + " (a number or a string with a unit: " +
                         acceptedUnits(q) + "), got " + jsonTypeName(v));
  }
  if (!b.contains(si)) {
    const std::string shown = v.is_string() ? v.get<std::string>() : v.dump();
    throw InputError(file, pointer,
                     std::string(quantityName(q)) + " " + shown + " out of range: must be " + b.describe(q));
  }
  return si;
}

double ObjectReader::quantity(const std::string& key, Quantity q, Bounds b) {
  return quantityValue(raw(key), q, file_, pointer(key), b);
}

double ObjectReader::quantity(const std::string& key, Quantity q, double defaultSi, Bounds b) {
  const Json* v = rawOptional(key);
  return v ? quantityValue(*v, q, file_, pointer(key), b) : defaultSi;
}

std::optional<double> ObjectReader::quantityOptional(const std::string& key, Quantity q, Bounds b) {
  const Json* v = rawOptional(key);
  if (!v) return std::nullopt;
  return quantityValue(*v, q, file_, pointer(key), b);
}

int64_t ObjectReader::integer(const std::string& key, Bounds b) {
  const Json& v = raw(key);
  if (!v.is_number_integer())
    fail(key, "expected an integer, got " + (v.is_number() ? std::string("a non-integer number ") + v.dump()
                                                           : jsonTypeName(v)));
  const int64_t n = v.get<int64_t>();
  if (!b.contains(static_cast<double>(n)))
    fail(key, "integer " + std::to_string(n) + " out of range: must be " + b.describe(Quantity::Dimensionless));
  return n;
}

int64_t ObjectReader::integer(const std::string& key, int64_t def, Bounds b) {
  if (!has(key)) {
    used_.insert(key);
    return def;
  }
  return integer(key, b);
}

std::string ObjectReader::string(const std::string& key) {
  const Json& v = raw(key);
  if (!v.is_string()) fail(key, "expected a string, got " + jsonTypeName(v));
  return v.get<std::string>();
}

std::string ObjectReader::string(const std::string& key, const std::string& def) {
  if (!has(key)) {
    used_.insert(key);
    return def;
  }
  return string(key);
}

bool ObjectReader::boolean(const std::string& key, bool def) {
  const Json* v = rawOptional(key);
  if (!v) return def;
  if (!v->is_boolean()) fail(key, "expected true or false, got " + jsonTypeName(*v));
  return v->get<bool>();
}

ObjectReader ObjectReader::object(const std::string& key) {
  return ObjectReader(raw(key), file_, pointer(key));
}

std::optional<ObjectReader> ObjectReader::objectOptional(const std::string& key) {
  const Json* v = rawOptional(key);
  if (!v) return std::nullopt;
  return ObjectReader(*v, file_, pointer(key));
}

void ObjectReader::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (!used_.count(it.key()))
      throw InputError(file_, pointer(it.key()), "unknown key '" + it.key() + "'");
  }
}

std::array<double, 3> ObjectReader::triple(const std::string& key, Quantity q, bool unit_vector) {
  const Json& a = raw(key);
  if (!a.is_array() || a.size() != 3) fail(key, "expected an array of 3 values [x, y, z]");
  std::array<double, 3> v{};
  for (size_t i = 0; i < 3; ++i) v[i] = quantityValue(a[i], q, file_, jsonPointerChild(pointer(key), i));
  if (unit_vector) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(n > 1e-9)) fail(key, "must be a non-zero vector");
    for (double& c : v) c /= n;
  }
  return v;
}

std::pair<double, double> ObjectReader::interval(const std::string& key, Quantity q) {
  const Json& a = raw(key);
  if (!a.is_array() || a.size() != 2) fail(key, "expected [lo, hi]");
  const double lo = quantityValue(a[0], q, file_, jsonPointerChild(pointer(key), size_t{0}));
  const double hi = quantityValue(a[1], q, file_, jsonPointerChild(pointer(key), size_t{1}));
  if (hi < lo) fail(key, "hi must be >= lo");
  return {lo, hi};
}

}  // namespace tagforge
