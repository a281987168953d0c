#include <gtest/gtest.h>

#include "core/json_reader.h"
#include "core/units.h"
#include "support/near.h"

using namespace tagforge;

TEST(Units, ParsesEveryConventionExample) {
  EXPECT_NEAR_REL(parseQuantity("23 mm", Quantity::Length), 0.023, 1e-15);
  EXPECT_NEAR_REL(parseQuantity("2.3 cm", Quantity::Length), 0.023, 1e-15);
  EXPECT_NEAR_REL(parseQuantity("0.75 m", Quantity::Length), 0.75, 1e-15);
  EXPECT_NEAR_REL(parseQuantity("79 GHz", Quantity::Frequency), 79e9, 1e-15);
  EXPECT_NEAR_REL(parseQuantity("79GHz", Quantity::Frequency), 79e9, 1e-15);
  EXPECT_NEAR_REL(parseQuantity("110 us", Quantity::Time), 110e-6, 1e-15);
  EXPECT_NEAR_REL(parseQuantity("45 deg", Quantity::Angle), kPi / 4, 1e-15);
  EXPECT_NEAR_REL(parseQuantity("0.5 rad", Quantity::Angle), 0.5, 1e-15);
  EXPECT_NEAR_REL(parseQuantity("12 dBm", Quantity::Power), 1e-3 * std::pow(10.0, 1.2), 1e-14);
  EXPECT_NEAR_REL(parseQuantity("10 dBi", Quantity::Gain), 10.0, 1e-14);
  EXPECT_NEAR_REL(parseQuantity("-20 dBsm", Quantity::Rcs), 0.01, 1e-14);
  EXPECT_NEAR_REL(parseQuantity("2.7 g/cm^3", Quantity::Density), 2700.0, 1e-14);
}

TEST(Units, BareNumbersAreSiExceptAnglesInDegrees) {
  EXPECT_EQ(parseQuantity("0.023", Quantity::Length), 0.023);
  EXPECT_NEAR_REL(parseQuantity("90", Quantity::Angle), kPi / 2, 1e-15);
  EXPECT_NEAR_REL(bareToSi(30.0, Quantity::Angle), kPi / 6, 1e-15);
  EXPECT_EQ(bareToSi(5.0, Quantity::Frequency), 5.0);
}

TEST(Units, RejectsUnknownUnitsAndNonFiniteNumbers) {
  EXPECT_THROW(parseQuantity("23 furlong", Quantity::Length), std::invalid_argument);
  EXPECT_THROW(parseQuantity("23 GHz", Quantity::Length), std::invalid_argument);
  EXPECT_THROW(parseQuantity("nan mm", Quantity::Length), std::invalid_argument);
  EXPECT_THROW(parseQuantity("inf", Quantity::Length), std::invalid_argument);
  EXPECT_THROW(parseQuantity("1e999 mm", Quantity::Length), std::invalid_argument);
  EXPECT_THROW(parseQuantity("", Quantity::Length), std::invalid_argument);
  EXPECT_THROW(parseQuantity("mm", Quantity::Length), std::invalid_argument);
  try {
    parseQuantity("3 parsec", Quantity::Length);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("allowed: m, cm, mm, um, in"), std::string::npos) << e.what();
  }
}

TEST(JsonReader, ReportsPointerOfUnknownKeyWrongTypeMissingAndRange) {
  const Json j = Json::parse(R"({"a": "3 mm", "b": {"c": 1, "typo": 2}, "n": 1.5, "s": 3})");
  auto expectError = [&](auto fn, const std::string& pointer, const std::string& words) {
    try {
      fn();
      ADD_FAILURE() << "expected InputError at " << pointer;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "spec.json");
      EXPECT_EQ(e.pointer(), pointer) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expectError([&] { ObjectReader r(j, "spec.json", ""); r.quantity("a", Quantity::Length); r.consume("n"); r.consume("s"); ObjectReader b = r.object("b"); b.integer("c"); b.finish(); }, "/b/typo", "unknown key");
  expectError([&] { ObjectReader r(j, "spec.json", ""); r.quantity("missing", Quantity::Length); }, "/missing", "missing required field");
  expectError([&] { ObjectReader r(j, "spec.json", ""); r.integer("n"); }, "/n", "integer");
  expectError([&] { ObjectReader r(j, "spec.json", ""); r.string("s"); }, "/s", "expected a string");
  expectError([&] { ObjectReader r(j, "spec.json", ""); r.quantity("a", Quantity::Length, Bounds{0.01, 1, false, false}); }, "/a", "out of range");
  ObjectReader r(j, "spec.json", "");
  EXPECT_NEAR_REL(r.quantity("a", Quantity::Length, Bounds::positive()), 3e-3, 1e-15);
}

TEST(JsonReader, EscapesPointerTokens) {
  EXPECT_EQ(jsonPointerChild("/x", "a/b~c"), "/x/a~1b~0c");
  EXPECT_EQ(jsonPointerChild("/x", size_t{3}), "/x/3");
}

TEST(Units, ValueListsAndRanges) {
  const auto th = parseValueList("30:65:5", Quantity::Angle);
  ASSERT_EQ(th.size(), 8u);
  EXPECT_NEAR_REL(th.front(), degToRad(30), 1e-15);
  EXPECT_EQ(th.back(), degToRad(65));
  EXPECT_EQ(parseValueList("45", Quantity::Angle).size(), 1u);
  const auto f = parseValueList("77GHz,79GHz,81GHz", Quantity::Frequency);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_NEAR_REL(f[1], 79e9, 1e-15);
  const auto fr = parseValueList("76GHz:81GHz:0.5GHz", Quantity::Frequency);
  ASSERT_EQ(fr.size(), 11u);
  EXPECT_NEAR_REL(fr.back(), 81e9, 1e-15);
  const auto two = parseValueList("0:90:2", Quantity::Angle);
  EXPECT_EQ(two.size(), 46u);
  EXPECT_THROW(parseValueList("30:20:5", Quantity::Angle), std::invalid_argument);
  EXPECT_THROW(parseValueList("30:40:0", Quantity::Angle), std::invalid_argument);
  EXPECT_THROW(parseValueList("30:40", Quantity::Angle), std::invalid_argument);
  EXPECT_THROW(parseValueList("79GHz,", Quantity::Frequency), std::invalid_argument);
}
