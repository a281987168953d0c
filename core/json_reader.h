#pragma once
// Typed, path-aware reading of spec JSON. Every read is checked (type, unit, range) and every
// key not read before finish() is an error reported with its JSON pointer, as pbrt rejects
// unused parameters. Errors are InputError(file, pointer, message).
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/units.h"

namespace tagforge {

using Json = nlohmann::json;

// Appends a key or an index to a JSON pointer with RFC 6901 escaping.
std::string jsonPointerChild(const std::string& pointer, const std::string& key);
std::string jsonPointerChild(const std::string& pointer, size_t index);
// A short description of a JSON value's type for messages: "a string", "a number", ...
std::string jsonTypeName(const Json& j);

// Loads a JSON file; a missing file or a parse error is an InputError naming the file.
Json loadJsonFile(const std::string& path);

struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false;  // true: value must be > lo, false: >= lo
  bool hiOpen = false;
  static Bounds positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Bounds nonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Bounds closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Bounds halfOpen(double lo, double hi) { return {lo, hi, false, true}; }
  static Bounds open(double lo, double hi) { return {lo, hi, true, true}; }
  bool contains(double v) const;
  std::string describe(Quantity q) const;
};

class ObjectReader {
 public:
  // Throws InputError if j is not an object.
  ObjectReader(const Json& j, std::string file, std::string pointer);

  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  std::string pointer(const std::string& key) const { return jsonPointerChild(pointer_, key); }
  bool has(const std::string& key) const;
  // Marks a key as consumed without reading it (for keys handled elsewhere).
  void consume(const std::string& key);

  const Json& raw(const std::string& key);  // required
  const Json* rawOptional(const std::string& key);

  // Dimensional values: a number (SI; degrees for angles) or a string with a unit.
  double quantity(const std::string& key, Quantity q, Bounds b = {});
  double quantity(const std::string& key, Quantity q, double defaultSi, Bounds b = {});
  std::optional<double> quantityOptional(const std::string& key, Quantity q, Bounds b = {});

  int64_t integer(const std::string& key, Bounds b = {});
  int64_t integer(const std::string& key, int64_t def, Bounds b = {});
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& def);
  bool boolean(const std::string& key, bool def);
  ObjectReader object(const std::string& key);
  std::optional<ObjectReader> objectOptional(const std::string& key);

  // Throws for every key that was not read (the first, in key order, is reported).
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  [[noreturn]] void failHere(const std::string& message) const;

  // Reads a dimensional value from any JSON node (used for arrays of quantities).
  static double quantityValue(const Json& v, Quantity q, const std::string& file,
                              const std::string& pointer, Bounds b = {});
  // An array of 3 quantities [x, y, z] (required key); with unit_vector, normalised (zero is an error).
  std::array<double, 3> triple(const std::string& key, Quantity q, bool unit_vector = false);
  // An array of 2 quantities [lo, hi] with hi >= lo (required key).
  std::pair<double, double> interval(const std::string& key, Quantity q);

 private:
  const Json& j_;
  std::string file_, pointer_;
  mutable std::set<std::string> used_;
};

}  // namespace tagforge
