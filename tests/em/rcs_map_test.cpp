// RCS map files (CSV long format + JSON sidecar, CONVENTIONS.md Files) and interpolation.
#include "em/rcs_map.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/sha256.h"
#include "core/units.h"
#include "support/near.h"
#include "tagforge/version.h"

namespace tagforge::em {
namespace {

namespace fs = std::filesystem;

const std::string kMonoHeader = "freq_hz,theta_deg,phi_deg,pol,rcs_m2,rcs_dbsm,s_re,s_im";
const std::string kBiHeader = "freq_hz,theta_deg,phi_deg,theta_s_deg,phi_s_deg,pol,rcs_m2,rcs_dbsm,s_re,s_im";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void spit(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
std::string joinLines(const std::vector<std::string>& ls) {
  std::string s;
  for (const auto& l : ls) s += l + "\n";
  return s;
}

// A map with awkward values: non-terminating decimals in the grids, signed zeros, a subnormal,
// huge and tiny amplitudes, an exact zero (dB floor).
RcsMap makeMap(bool bistatic, std::vector<Pol> pols = {Pol::VV, Pol::HH, Pol::HV}) {
  RcsMap m;
  m.meta.tool_version = "0.1.0-test";
  m.meta.input = "specs/trihedral.json";
  m.meta.input_sha256 = sha256Hex("{\"type\": \"trihedral\"}");
  m.meta.method = "sbr";
  m.meta.rays_per_lambda = 10.5;
  m.meta.max_bounces = 7;
  m.meta.frequencies_hz = {76.5e9, 79e9 + 1.0 / 3.0, 81e9};
  m.meta.theta_deg = {0.0, 0.1, 1.0 / 3.0, 45.0, 89.999999999999};
  m.meta.phi_deg = {-30.0, -0.0, 22.5};
  if (bistatic) {
    m.meta.theta_s_deg = 54.735610317245346;
    m.meta.phi_s_deg = -0.1;
  }
  m.meta.pols = std::move(pols);
  m.meta.wall_time_s = 1.25;
  m.meta.extra = {{"rays_traced", 123456}, {"mesh_triangles", 12}, {"note", "x"}};
  m.allocate();
  for (size_t k = 0; k < m.s.size(); ++k) {
    const double a = std::sin(0.37 * static_cast<double>(k) + 0.1) * std::pow(10.0, static_cast<double>(k % 7) - 3);
    const double b = std::cos(1.3 * static_cast<double>(k)) / 3.0;
    m.s[k] = Complex(a, b);
  }
  m.s[0] = Complex(0.0, 0.0);
  m.s[1] = Complex(-0.0, 4.9406564584124654e-324);  // subnormal: rcs_m2 underflows to 0
  m.s[2] = Complex(1e150, -1e-150);
  m.s[3] = Complex(-1e-20, 0.0);  // rcs below the dB floor
  return m;
}

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void expectSameBits(double a, double b, const std::string& what) {
  EXPECT_EQ(std::bit_cast<uint64_t>(a), std::bit_cast<uint64_t>(b)) << what << ": " << a << " vs " << b;
}
void expectSameBits(const std::vector<double>& a, const std::vector<double>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) expectSameBits(a[i], b[i], what + "[" + std::to_string(i) + "]");
}

void expectSameMap(const RcsMap& a, const RcsMap& b) {
  EXPECT_EQ(a.meta.tool_version, b.meta.tool_version);
  EXPECT_EQ(a.meta.input, b.meta.input);
  EXPECT_EQ(a.meta.input_sha256, b.meta.input_sha256);
  EXPECT_EQ(a.meta.method, b.meta.method);
  expectSameBits(a.meta.rays_per_lambda, b.meta.rays_per_lambda, "rays_per_lambda");
  EXPECT_EQ(a.meta.max_bounces, b.meta.max_bounces);
  expectSameBits(a.meta.frequencies_hz, b.meta.frequencies_hz, "frequencies_hz");
  expectSameBits(a.meta.theta_deg, b.meta.theta_deg, "theta_deg");
  expectSameBits(a.meta.phi_deg, b.meta.phi_deg, "phi_deg");
  ASSERT_EQ(a.meta.theta_s_deg.has_value(), b.meta.theta_s_deg.has_value());
  ASSERT_EQ(a.meta.phi_s_deg.has_value(), b.meta.phi_s_deg.has_value());
  if (a.meta.theta_s_deg) {
    expectSameBits(*a.meta.theta_s_deg, *b.meta.theta_s_deg, "theta_s_deg");
    expectSameBits(*a.meta.phi_s_deg, *b.meta.phi_s_deg, "phi_s_deg");
  }
  EXPECT_EQ(a.meta.pols, b.meta.pols);
  expectSameBits(a.meta.wall_time_s, b.meta.wall_time_s, "wall_time_s");
  EXPECT_EQ(a.meta.extra, b.meta.extra);
  ASSERT_EQ(a.s.size(), b.s.size());
  for (size_t k = 0; k < a.s.size(); ++k) {
    expectSameBits(a.s[k].real(), b.s[k].real(), "s_re[" + std::to_string(k) + "]");
    expectSameBits(a.s[k].imag(), b.s[k].imag(), "s_im[" + std::to_string(k) + "]");
  }
}

class RcsMapFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> n{0};
    dir_ = fs::temp_directory_path() /
           ("tagforge_rcs_map_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    csv_ = (dir_ / "map.csv").string();
    json_ = (dir_ / "map.json").string();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::set<std::string> entries(const fs::path& d) const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(d)) out.insert(e.path().filename().string());
    return out;
  }
  // Runs f, expects an InputError and returns it.
  InputError expectInputError(const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << "expected an InputError";
    return InputError("", "", "");
  }
  InputError readError() {
    return expectInputError([&] { (void)readRcsMap(csv_); });
  }
  static bool contains(const InputError& e, const std::string& s) {
    return std::string(e.what()).find(s) != std::string::npos;
  }
  // Rewrites the sidecar through f.
  void editSidecar(const std::function<void(Json&)>& f) {
    Json j = Json::parse(slurp(json_));
    f(j);
    spit(json_, j.dump(2));
  }
  void editCsv(const std::function<void(std::vector<std::string>&)>& f) {
    auto ls = lines(slurp(csv_));
    f(ls);
    spit(csv_, joinLines(ls));
  }

  fs::path dir_;
  std::string csv_, json_;
};

TEST_F(RcsMapFiles, RcsMapRoundTripMonostaticIsBitExact) {
  const RcsMap m = makeMap(false);
  writeRcsMap(m, csv_);
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"map.csv", "map.json"}));
  const std::string text = slurp(csv_);
  const auto ls = lines(text);
  ASSERT_EQ(ls.size(), 1 + m.s.size());
  EXPECT_EQ(ls[0], kMonoHeader);
  // Row order: freq, theta, phi, pol (pol fastest); 17 significant digits; dB floor.
  EXPECT_EQ(ls[1], "76500000000,0,-30,VV,0,-300,0,0");
  EXPECT_EQ(ls[2], "76500000000,0,-30,HH,0,-300,-0,4.9406564584124654e-324");
  for (size_t k = 0; k < 12; ++k) {  // every number is %.17g
    const size_t pi = (k / 3) % 3, ti = k / 9;
    const double sigma = std::norm(m.s[k]);
    const double db = sigma > 0 ? std::max(10 * std::log10(sigma), -300.0) : -300.0;
    EXPECT_EQ(ls[1 + k], g17(76.5e9) + "," + g17(m.meta.theta_deg[ti]) + "," + g17(m.meta.phi_deg[pi]) + "," +
                             polName(m.meta.pols[k % 3]) + "," + g17(sigma) + "," + g17(db) + "," +
                             g17(m.s[k].real()) + "," + g17(m.s[k].imag()));
  }
  EXPECT_EQ(ls[4].substr(0, 20), "76500000000,0,-0,VV,");
  EXPECT_NE(ls[4].find(",-300,"), std::string::npos) << ls[4];  // 1e-40 m^2 is below the floor
  EXPECT_EQ(ls[10].substr(0, 36), "76500000000,0.10000000000000001,-30,");

  const RcsMap r = readRcsMap(csv_);
  EXPECT_FALSE(r.bistatic());
  expectSameMap(m, r);

  // The sidecar schema.
  const Json j = Json::parse(slurp(json_));
  EXPECT_EQ(j.at("tool"), "tagforge");
  EXPECT_EQ(j.at("tool_version"), "0.1.0-test");
  EXPECT_EQ(j.at("input"), "specs/trihedral.json");
  EXPECT_EQ(j.at("method"), "sbr");
  EXPECT_EQ(j.at("max_bounces"), 7);
  EXPECT_EQ(j.at("polarizations"), Json({"VV", "HH", "HV"}));
  EXPECT_EQ(j.at("samples"), m.s.size());
  EXPECT_EQ(j.at("columns"), Json({"freq_hz", "theta_deg", "phi_deg", "pol", "rcs_m2", "rcs_dbsm", "s_re", "s_im"}));
  EXPECT_EQ(j.at("csv_sha256"), sha256Hex(text));
  EXPECT_EQ(j.at("extra").at("rays_traced"), 123456);
  EXPECT_FALSE(j.contains("theta_s_deg"));
  EXPECT_FALSE(j.contains("phi_s_deg"));
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  EXPECT_EQ(keys, (std::set<std::string>{"tool", "tool_version", "input", "input_sha256", "method", "rays_per_lambda",
                                         "max_bounces", "frequencies_hz", "theta_deg", "phi_deg", "polarizations",
                                         "wall_time_s", "samples", "columns", "csv_sha256", "extra"}));
}

TEST_F(RcsMapFiles, RcsMapRoundTripBistaticIsBitExact) {
  const RcsMap m = makeMap(true, {Pol::HV, Pol::VH, Pol::VV, Pol::HH});
  writeRcsMap(m, csv_);
  const auto ls = lines(slurp(csv_));
  ASSERT_EQ(ls.size(), 1 + m.s.size());
  EXPECT_EQ(ls[0], kBiHeader);
  EXPECT_EQ(ls[1], "76500000000,0,-30,54.735610317245346,-0.10000000000000001,HV,0,-300,0,0");
  const RcsMap r = readRcsMap(csv_);
  EXPECT_TRUE(r.bistatic());
  expectSameMap(m, r);
  const Json j = Json::parse(slurp(json_));
  EXPECT_EQ(j.at("columns").size(), 10u);
  EXPECT_TRUE(j.at("theta_s_deg").is_number());
  EXPECT_TRUE(j.at("phi_s_deg").is_number());
}

TEST_F(RcsMapFiles, RcsMapRoundTripSingleValueAxesAndDecreasingGrid) {
  RcsMap m;
  m.meta.method = "po";
  m.meta.frequencies_hz = {79e9};
  m.meta.theta_deg = {65.0, 50.0, 35.0};  // decreasing is allowed
  m.meta.phi_deg = {0.0};
  m.meta.pols = {Pol::VV};
  m.allocate();
  m.s = {Complex(1, 2), Complex(3, 4), Complex(5, 6)};
  writeRcsMap(m, csv_);
  const RcsMap r = readRcsMap(csv_);
  EXPECT_EQ(r.meta.tool_version, kVersion);  // the writer fills in the build's version when empty
  m.meta.tool_version = kVersion;
  expectSameMap(m, r);
}

TEST_F(RcsMapFiles, RcsMapHeaderMismatchIsInputErrorOnLine1) {
  writeRcsMap(makeMap(false), csv_);
  editCsv([](auto& ls) { ls[0] = "freq_hz,theta_deg,phi_deg,pol,rcs_m2,rcs_db,s_re,s_im"; });
  const InputError e = readError();
  EXPECT_EQ(e.file(), csv_);
  EXPECT_TRUE(contains(e, "line 1: header")) << e.what();
  EXPECT_TRUE(contains(e, kMonoHeader)) << e.what();

  // A bistatic header over a monostatic sidecar.
  writeRcsMap(makeMap(false), csv_);
  editCsv([](auto& ls) { ls[0] = kBiHeader; });
  const InputError e2 = readError();
  EXPECT_EQ(e2.file(), csv_);
  EXPECT_TRUE(contains(e2, "line 1:")) << e2.what();
  EXPECT_TRUE(contains(e2, "bistatic")) << e2.what();

  // An empty file.
  spit(csv_, "");
  const InputError e3 = readError();
  EXPECT_TRUE(contains(e3, "line 1: file is empty")) << e3.what();
}

TEST_F(RcsMapFiles, RcsMapMissingFilesAreInputErrors) {
  const InputError e0 = readError();  // no CSV
  EXPECT_EQ(e0.file(), csv_);
  writeRcsMap(makeMap(false), csv_);
  fs::remove(json_);
  const InputError e = readError();
  EXPECT_EQ(e.file(), json_);
  EXPECT_TRUE(contains(e, "missing")) << e.what();
  EXPECT_TRUE(contains(e, csv_)) << e.what();
  // An unparsable sidecar.
  spit(json_, "{\"tool\": ");
  const InputError e2 = readError();
  EXPECT_EQ(e2.file(), json_);
  EXPECT_TRUE(contains(e2, "invalid JSON")) << e2.what();
}

TEST_F(RcsMapFiles, RcsMapSidecarGridMismatchNamesTheField) {
  writeRcsMap(makeMap(false), csv_);
  const std::string good = slurp(json_);
  editSidecar([](Json& j) { j["theta_deg"][2] = 0.34; });
  InputError e = readError();
  EXPECT_EQ(e.file(), csv_);
  EXPECT_TRUE(contains(e, "sidecar /theta_deg does not match the rows")) << e.what();
  EXPECT_TRUE(contains(e, "line 20:")) << e.what();  // first row with theta index 2 (3 pols x 3 phi x 2)

  spit(json_, good);
  editSidecar([](Json& j) { j["frequencies_hz"][1] = 79.1e9; });
  e = readError();
  EXPECT_TRUE(contains(e, "sidecar /frequencies_hz does not match the rows")) << e.what();

  spit(json_, good);
  editSidecar([](Json& j) { j["phi_deg"][0] = -29.0; });
  e = readError();
  EXPECT_TRUE(contains(e, "line 2: sidecar /phi_deg does not match the rows")) << e.what();

  spit(json_, good);
  editSidecar([](Json& j) { j["polarizations"] = {"VV", "HV", "HH"}; });
  e = readError();
  EXPECT_TRUE(contains(e, "line 3: sidecar /polarizations does not match the rows")) << e.what();

  // A grid with fewer theta values: the sample count in the sidecar disagrees with its grid...
  spit(json_, good);
  editSidecar([](Json& j) { j["theta_deg"].erase(4); });
  e = readError();
  EXPECT_EQ(e.file(), json_);
  EXPECT_EQ(e.pointer(), "/samples");
  // A row too many in the CSV.
  spit(json_, good);
  editCsv([](auto& ls) { ls.push_back(ls.back()); });
  e = readError();
  EXPECT_EQ(e.file(), csv_);
  EXPECT_TRUE(contains(e, "line 137: more rows than the sidecar's grid")) << e.what();

  // Columns, bistatic keys, duplicate pols, non-monotonic grids.
  editCsv([](auto& ls) { ls.pop_back(); });
  spit(json_, good);
  editSidecar([](Json& j) { j["columns"][4] = "sigma"; });
  e = readError();
  EXPECT_EQ(e.pointer(), "/columns");
  spit(json_, good);
  editSidecar([](Json& j) { j["theta_s_deg"] = 10; });
  e = readError();
  EXPECT_EQ(e.file(), json_);
  EXPECT_EQ(e.pointer(), "/phi_s_deg");
  spit(json_, good);
  editSidecar([](Json& j) { j["polarizations"][2] = "VV"; });
  e = readError();
  EXPECT_EQ(e.pointer(), "/polarizations/2");
  spit(json_, good);
  editSidecar([](Json& j) { j["polarizations"][2] = "XY"; });
  e = readError();
  EXPECT_EQ(e.pointer(), "/polarizations/2");
  spit(json_, good);
  editSidecar([](Json& j) { j["theta_deg"][3] = 0.2; });
  e = readError();
  EXPECT_EQ(e.pointer(), "/theta_deg");
  EXPECT_TRUE(contains(e, "strictly increasing")) << e.what();
  spit(json_, good);
  editSidecar([](Json& j) { j["frequencies_hz"][0] = "76.5 GHz"; });
  e = readError();
  EXPECT_EQ(e.pointer(), "/frequencies_hz/0");
  spit(json_, good);
  editSidecar([](Json& j) { j.erase("method"); });
  e = readError();
  EXPECT_EQ(e.pointer(), "/method");
  spit(json_, good);
  editSidecar([](Json& j) { j["input_sha256"] = "abc"; });
  e = readError();
  EXPECT_EQ(e.pointer(), "/input_sha256");

  spit(json_, good);
  EXPECT_NO_THROW((void)readRcsMap(csv_));
}

TEST_F(RcsMapFiles, RcsMapUnknownSidecarKeyIsErrorWithPointer) {
  writeRcsMap(makeMap(false), csv_);
  editSidecar([](Json& j) { j["rays_per_wavelength"] = 10; });
  const InputError e = readError();
  EXPECT_EQ(e.file(), json_);
  EXPECT_EQ(e.pointer(), "/rays_per_wavelength");
  EXPECT_TRUE(contains(e, "unknown key")) << e.what();
}

TEST_F(RcsMapFiles, RcsMapTruncatedFileIsInputError) {
  const RcsMap m = makeMap(false);
  writeRcsMap(m, csv_);
  const std::string full = slurp(csv_);
  const auto ls = lines(full);

  // Cut at a line boundary: rows missing.
  spit(csv_, joinLines(std::vector<std::string>(ls.begin(), ls.begin() + 11)));
  InputError e = readError();
  EXPECT_EQ(e.file(), csv_);
  EXPECT_TRUE(contains(e, "line 12: the file ends after 10 data rows")) << e.what();
  EXPECT_TRUE(contains(e, std::to_string(m.s.size()))) << e.what();

  // Cut in the middle of a line (a killed writer without the atomic rename).
  spit(csv_, full.substr(0, full.size() / 2));
  e = readError();
  EXPECT_EQ(e.file(), csv_);
  EXPECT_TRUE(contains(e, "line ")) << e.what();

  // Only the header.
  spit(csv_, kMonoHeader + "\n");
  e = readError();
  EXPECT_TRUE(contains(e, "ends after 0 data rows")) << e.what();

  // A row with a column missing.
  spit(csv_, full);
  editCsv([](auto& ls2) { ls2[5] = ls2[5].substr(0, ls2[5].rfind(',')); });
  e = readError();
  EXPECT_TRUE(contains(e, "line 6: expected 8 comma-separated columns")) << e.what();

  // An empty line in the middle.
  spit(csv_, full);
  editCsv([](auto& ls2) { ls2.insert(ls2.begin() + 3, ""); });
  e = readError();
  EXPECT_TRUE(contains(e, "line 4: empty line")) << e.what();
}

TEST_F(RcsMapFiles, RcsMapBadCellsNameLineAndColumn) {
  writeRcsMap(makeMap(false), csv_);
  const std::string full = slurp(csv_);
  auto replaceCell = [&](size_t line, size_t col, const std::string& v) {
    spit(csv_, full);
    editCsv([&](auto& ls) {
      std::vector<std::string> cells;
      std::stringstream ss(ls[line - 1]);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      cells[col] = v;
      std::string row;
      for (size_t i = 0; i < cells.size(); ++i) row += (i ? "," : "") + cells[i];
      ls[line - 1] = row;
    });
  };
  replaceCell(3, 6, "abc");
  InputError e = readError();
  EXPECT_EQ(e.file(), csv_);
  EXPECT_TRUE(contains(e, "line 3, column s_re: 'abc' is not a finite number")) << e.what();
  replaceCell(7, 0, "7.9e10GHz");
  e = readError();
  EXPECT_TRUE(contains(e, "line 7, column freq_hz")) << e.what();
  replaceCell(8, 7, "nan");
  e = readError();
  EXPECT_TRUE(contains(e, "line 8, column s_im")) << e.what();
  replaceCell(9, 5, "-inf");
  e = readError();
  EXPECT_TRUE(contains(e, "line 9, column rcs_dbsm")) << e.what();
  replaceCell(10, 4, "");
  e = readError();
  EXPECT_TRUE(contains(e, "line 10, column rcs_m2")) << e.what();
  replaceCell(11, 3, "XX");
  e = readError();
  EXPECT_TRUE(contains(e, "line 11, column pol: unknown polarization 'XX'")) << e.what();
  // Inconsistent values: rcs_m2 is not |s|^2, rcs_dbsm is not 10 log10(rcs_m2).
  replaceCell(12, 4, "0.5");
  e = readError();
  EXPECT_TRUE(contains(e, "line 12, column rcs_m2")) << e.what();
  EXPECT_TRUE(contains(e, "|s|^2")) << e.what();
  replaceCell(2, 5, "-299");
  e = readError();
  EXPECT_TRUE(contains(e, "line 2, column rcs_dbsm")) << e.what();
}

TEST_F(RcsMapFiles, RcsMapStaleCsvBesideNewSidecarIsRefused) {
  // Same grid, different samples: only csv_sha256 can tell the pair was not written together
  // (e.g. a run killed between the two renames).
  RcsMap a = makeMap(false);
  writeRcsMap(a, csv_);
  const std::string oldCsv = slurp(csv_);
  RcsMap b = a;
  b.s[17] *= 2.0;
  writeRcsMap(b, csv_);
  spit(csv_, oldCsv);
  const InputError e = readError();
  EXPECT_EQ(e.file(), csv_);
  EXPECT_TRUE(contains(e, "csv_sha256")) << e.what();
  // A sidecar without csv_sha256 (hand-made) is accepted, with every other check.
  editSidecar([](Json& j) { j.erase("csv_sha256"); });
  const RcsMap r = readRcsMap(csv_);
  EXPECT_EQ(r.s[17], a.s[17]);
}

TEST_F(RcsMapFiles, RcsMapToleratesCrLfAndTrailingBlankLines) {
  const RcsMap m = makeMap(false);
  writeRcsMap(m, csv_);
  editSidecar([](Json& j) { j.erase("csv_sha256"); });
  std::string crlf;
  for (const auto& l : lines(slurp(csv_))) crlf += l + "\r\n";
  spit(csv_, crlf + "\r\n\n");
  expectSameMap(m, readRcsMap(csv_));
}

TEST_F(RcsMapFiles, RcsMapWriteIntoMissingDirectoryLeavesNothing) {
  const fs::path missing = dir_ / "no_such_dir";
  const std::string p = (missing / "map.csv").string();
  try {
    writeRcsMap(makeMap(false), p);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p);
    EXPECT_TRUE(std::string(e.what()).find("cannot write") != std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_TRUE(entries(dir_).empty());
}

TEST_F(RcsMapFiles, RcsMapFailedWriteKeepsEarlierMap) {
  const RcsMap a = makeMap(false);
  writeRcsMap(a, csv_);
  const std::string csvBytes = slurp(csv_), jsonBytes = slurp(json_);

  // An inconsistent map (programming error) is refused before any file is touched.
  RcsMap bad = makeMap(false);
  bad.s[5] = Complex(std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_THROW(writeRcsMap(bad, csv_), InternalError);
  RcsMap shortMap = makeMap(false);
  shortMap.s.pop_back();
  EXPECT_THROW(writeRcsMap(shortMap, csv_), InternalError);
  RcsMap dupGrid = makeMap(false);
  dupGrid.meta.theta_deg[1] = dupGrid.meta.theta_deg[0];
  EXPECT_THROW(writeRcsMap(dupGrid, csv_), InternalError);
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"map.csv", "map.json"}));
  EXPECT_EQ(slurp(csv_), csvBytes);
  EXPECT_EQ(slurp(json_), jsonBytes);

  // A failed read leaves the files alone.
  editSidecar([](Json& j) { j["bogus"] = 1; });
  const std::string edited = slurp(json_);
  EXPECT_THROW((void)readRcsMap(csv_), InputError);
  EXPECT_EQ(slurp(json_), edited);
  EXPECT_EQ(slurp(csv_), csvBytes);
  spit(json_, jsonBytes);
  expectSameMap(a, readRcsMap(csv_));
}

TEST_F(RcsMapFiles, RcsMapFailedCommitRestoresEarlierSidecar) {
  // The CSV's rename (the commit point) fails because a directory is in the way; the sidecar,
  // already renamed, must be put back as it was and no temporary file may remain.
  const std::string csvDir = (dir_ / "blocked.csv").string(), jsonPath = (dir_ / "blocked.json").string();
  fs::create_directories(fs::path(csvDir) / "occupied");
  spit(jsonPath, "{\"earlier\": true}\n");
  try {
    writeRcsMap(makeMap(false), csvDir);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), csvDir);
  }
  EXPECT_EQ(slurp(jsonPath), "{\"earlier\": true}\n");
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"blocked.csv", "blocked.json"}));
  EXPECT_EQ(entries(csvDir), (std::set<std::string>{"occupied"}));

  // Without an earlier sidecar, none is left behind.
  fs::remove(jsonPath);
  EXPECT_THROW(writeRcsMap(makeMap(false), csvDir), InputError);
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"blocked.csv"}));
}

TEST(RcsMapPaths, RcsMapSidecarPath) {
  EXPECT_EQ(sidecarPath("out/map.csv"), "out/map.json");
  EXPECT_EQ(sidecarPath("map.csv"), "map.json");
  EXPECT_EQ(sidecarPath("a.b/map"), "a.b/map.json");
  EXPECT_EQ(sidecarPath("map.txt"), "map.txt.json");
}

TEST(RcsMapGrid, RcsMapIndexIsPolFastest) {
  RcsMap m;
  m.meta.frequencies_hz = {1e9, 2e9};
  m.meta.theta_deg = {0, 10, 20};
  m.meta.phi_deg = {0, 5, 10, 15};
  m.meta.pols = {Pol::VV, Pol::HH};
  m.allocate();
  EXPECT_EQ(m.s.size(), 2u * 3u * 4u * 2u);
  EXPECT_EQ(m.index(0, 0, 0, 1), 1u);
  EXPECT_EQ(m.index(0, 0, 1, 0), 2u);
  EXPECT_EQ(m.index(0, 1, 0, 0), 8u);
  EXPECT_EQ(m.index(1, 0, 0, 0), 24u);
  EXPECT_EQ(m.index(1, 2, 3, 1), 47u);
  EXPECT_THROW((void)m.index(2, 0, 0, 0), InternalError);
}

// ------------------------------------------------------------------------------------------------
// Interpolation

// Fills the map with f(freq_hz, theta_rad, phi_rad, pol index).
template <class F>
RcsMap gridMap(std::vector<double> f, std::vector<double> t, std::vector<double> p, std::vector<Pol> pols, F fn) {
  RcsMap m;
  m.meta.frequencies_hz = std::move(f);
  m.meta.theta_deg = std::move(t);
  m.meta.phi_deg = std::move(p);
  m.meta.pols = std::move(pols);
  m.allocate();
  for (size_t a = 0; a < m.meta.frequencies_hz.size(); ++a)
    for (size_t b = 0; b < m.meta.theta_deg.size(); ++b)
      for (size_t c = 0; c < m.meta.phi_deg.size(); ++c)
        for (size_t d = 0; d < m.meta.pols.size(); ++d)
          m.at(a, b, c, d) = fn(m.meta.frequencies_hz[a], degToRad(m.meta.theta_deg[b]), degToRad(m.meta.phi_deg[c]), d);
  return m;
}

// A field linear in each coordinate (non-uniform grids; theta decreasing).
Complex linearField(double f, double t, double p, size_t pol) {
  const double fg = f * 1e-9;
  return Complex(0.5 + 0.25 * fg - 1.5 * t + 0.75 * p + static_cast<double>(pol),
                 -2.0 + 0.125 * fg + 0.5 * t - 0.3 * p);
}
// Trilinear of a product-free linear field is exact; add a bilinear term to test the weights.
Complex multilinearField(double f, double t, double p, size_t pol) {
  const double fg = f * 1e-9 - 78.0;
  return linearField(f, t, p, pol) + Complex(0.3 * fg * t * p, -0.2 * fg * t + 0.7 * t * p);
}

RcsMap linearMap() {
  return gridMap({76e9, 77.5e9, 81e9}, {70.0, 52.0, 45.0, 10.0, 0.0}, {-30.0, -10.0, 0.0, 12.5, 30.0},
                 {Pol::VV, Pol::HV}, multilinearField);
}

TEST(RcsMapInterp, RcsMapExactAtNodes) {
  const RcsMap m = linearMap();
  for (size_t a = 0; a < 3; ++a)
    for (size_t b = 0; b < 5; ++b)
      for (size_t c = 0; c < 5; ++c)
        for (size_t d = 0; d < 2; ++d) {
          const double f = m.meta.frequencies_hz[a], t = degToRad(m.meta.theta_deg[b]),
                       p = degToRad(m.meta.phi_deg[c]);
          const Complex s = m.interpolateAmplitude(f, t, p, m.meta.pols[d]);
          EXPECT_EQ(s, m.at(a, b, c, d)) << a << b << c << d;
          EXPECT_EQ(m.interpolateRcs(f, t, p, m.meta.pols[d]), std::norm(m.at(a, b, c, d))) << a << b << c << d;
        }
}

TEST(RcsMapInterp, RcsMapLinearBetweenNodes) {
  const RcsMap m = linearMap();
  int checked = 0;
  for (double fg : {76.0, 76.3, 77.5, 78.9, 80.99, 81.0})
    for (double td : {0.0, 3.7, 10.0, 44.9, 47.5, 69.0, 70.0})
      for (double pd : {-30.0, -29.5, -5.0, 6.25, 29.99}) {
        const double f = fg * 1e9, t = degToRad(td), p = degToRad(pd);
        for (size_t d = 0; d < 2; ++d) {
          const Complex want = multilinearField(f, t, p, d);
          const Complex got = m.interpolateAmplitude(f, t, p, m.meta.pols[d]);
          EXPECT_NEAR_REL(got.real(), want.real(), 1e-12);
          EXPECT_NEAR_REL(got.imag(), want.imag(), 1e-12);
          ++checked;
        }
      }
  EXPECT_EQ(checked, 6 * 7 * 5 * 2);
  // Strictly inside a cell the value is the weighted mean of its 8 corners.
  const Complex mid = m.interpolateAmplitude(78e9, degToRad(48.5), degToRad(-20.0), Pol::VV);
  Complex sum = 0;
  for (size_t a : {1u, 2u})
    for (size_t b : {1u, 2u})
      for (size_t c : {0u, 1u}) {
        const double wf = a == 1 ? (81.0 - 78.0) / 3.5 : (78.0 - 77.5) / 3.5;
        sum += wf * 0.5 * 0.5 * m.at(a, b, c, 0);  // theta and phi halfway
      }
  EXPECT_NEAR_REL(mid.real(), sum.real(), 1e-12);
  EXPECT_NEAR_REL(mid.imag(), sum.imag(), 1e-12);
}

TEST(RcsMapInterp, RcsMapRcsInterpolatesInDb) {
  // sigma = 10^(dB/10) with dB linear in (f, theta, phi): dB interpolation is exact, while a
  // linear interpolation of sigma (or |s|) would be off by a lot over 40 dB.
  auto db = [](double f, double t, double p) { return -40.0 + 5.0 * (f * 1e-9 - 76.0) + 20.0 * t - 10.0 * p; };
  const RcsMap m = gridMap({76e9, 78e9, 81e9}, {0.0, 30.0, 90.0}, {-20.0, 0.0, 40.0}, {Pol::HH},
                           [&](double f, double t, double p, size_t) {
                             return std::polar(std::sqrt(std::pow(10.0, db(f, t, p) / 10.0)), 3.0 * t + p);
                           });
  for (double fg : {76.0, 77.1, 79.9})
    for (double td : {1.0, 17.0, 60.0, 89.0})
      for (double pd : {-19.0, 0.5, 33.0}) {
        const double f = fg * 1e9, t = degToRad(td), p = degToRad(pd);
        EXPECT_NEAR_REL(m.interpolateRcs(f, t, p, Pol::HH), std::pow(10.0, db(f, t, p) / 10.0), 1e-11);
      }

  // A power law sigma ~ f^4 between two frequencies: the midpoint in f gives the geometric mean.
  const RcsMap pl = gridMap({70e9, 90e9}, {45.0}, {0.0}, {Pol::VV}, [](double f, double, double, size_t) {
    return Complex(std::pow(f * 1e-10, 2.0), 0.0);
  });
  const double s1 = std::pow(7.0, 4.0), s2 = std::pow(9.0, 4.0);
  EXPECT_NEAR_REL(pl.interpolateRcs(80e9, degToRad(45.0), 0.0, Pol::VV), std::sqrt(s1 * s2), 1e-12);
  // At a quarter: s1^(3/4) s2^(1/4).
  EXPECT_NEAR_REL(pl.interpolateRcs(75e9, degToRad(45.0), 0.0, Pol::VV), std::pow(s1, 0.75) * std::pow(s2, 0.25),
                  1e-12);
}

TEST(RcsMapInterp, RcsMapRcsFloorForZeros) {
  const RcsMap m = gridMap({79e9}, {0.0, 10.0}, {0.0}, {Pol::VV, Pol::HV}, [](double, double t, double, size_t pol) {
    return pol == 0 ? Complex(t > 0 ? 1.0 : 0.0, 0.0) : Complex(0.0, 0.0);
  });
  // All corners zero -> exactly zero.
  EXPECT_EQ(m.interpolateRcs(79e9, degToRad(5.0), 0.0, Pol::HV), 0.0);
  // Zero (as -300 dBsm) mixed with 0 dBsm: halfway is -150 dBsm.
  EXPECT_NEAR_REL(m.interpolateRcs(79e9, degToRad(5.0), 0.0, Pol::VV), 1e-15, 1e-9);
  EXPECT_EQ(m.interpolateRcs(79e9, 0.0, 0.0, Pol::VV), 0.0);
}

TEST(RcsMapInterp, RcsMapSingleValueAxes) {
  const RcsMap m = gridMap({79e9}, {0.0}, {-15.0, 15.0}, {Pol::VV}, [](double, double, double p, size_t) {
    return Complex(1.0 + p, 2.0);
  });
  // Exact and within 1e-9 relative / 1e-12 rad.
  EXPECT_EQ(m.interpolateAmplitude(79e9, 0.0, 0.0, Pol::VV), Complex(1.0, 2.0));
  EXPECT_NEAR_REL(m.interpolateAmplitude(79e9 * (1 + 5e-10), 5e-13, degToRad(7.5), Pol::VV).real(),
                  1.0 + degToRad(7.5), 1e-14);
  auto err = [&](double f, double t, double p) -> std::string {
    try {
      (void)m.interpolateAmplitude(f, t, p, Pol::VV);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string ef = err(79e9 * (1 + 1e-8), 0.0, 0.0);
  EXPECT_NE(ef.find("frequency"), std::string::npos) << ef;
  EXPECT_NE(ef.find("79 GHz"), std::string::npos) << ef;
  const std::string et = err(79e9, 1e-11, 0.0);
  EXPECT_NE(et.find("theta"), std::string::npos) << et;
  EXPECT_NE(et.find("only theta value 0 deg"), std::string::npos) << et;
  EXPECT_THROW((void)m.interpolateRcs(79e9, degToRad(1.0), 0.0, Pol::VV), InputError);
}

TEST(RcsMapInterp, RcsMapOutOfRangeErrors) {
  const RcsMap m = linearMap();  // 76-81 GHz, theta 0-70 (decreasing), phi -30..30
  auto err = [&](double f, double td, double pd, Pol pol = Pol::VV) -> std::string {
    try {
      (void)m.interpolateAmplitude(f, degToRad(td), degToRad(pd), pol);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(err(82e9, 10, 0), "frequency 82 GHz is outside the map's frequency range [76 GHz, 81 GHz]");
  EXPECT_EQ(err(79e9, 71, 0), "theta 71 deg is outside the map's theta range [0 deg, 70 deg]");
  EXPECT_EQ(err(79e9, -0.5, 0), "theta -0.5 deg is outside the map's theta range [0 deg, 70 deg]");
  EXPECT_EQ(err(79e9, 10, 31), "phi 31 deg is outside the map's phi range [-30 deg, 30 deg]");
  EXPECT_NE(err(79e9, 10, 0, Pol::HH).find("polarization HH is not in this RCS map (it has VV, HV)"),
            std::string::npos);
  EXPECT_NE(err(std::nan(""), 10, 0).find("not a finite number"), std::string::npos);
  EXPECT_THROW((void)m.interpolateRcs(75e9, 0.0, 0.0, Pol::VV), InputError);
  // Rounding at the edges (1e-9 relative, 1e-12 rad) is accepted and clamped.
  EXPECT_EQ(err(81e9 * (1 + 1e-12), 70.0 * (1 + 1e-12), -30.0 * (1 + 1e-12)), "");
  EXPECT_EQ(err(79e9, -1e-11, 0), "");
}

}  // namespace
}  // namespace tagforge::em
