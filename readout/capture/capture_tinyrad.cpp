// Analog Devices EVAL-TINYRAD captures as its MATLAB tooling saves them: a MAT-file (v5; v7.3 via
// libmatio's HDF5 support) with a matrix `Data` of BrdGetData() blocks side by side:
//   rows:    2 header rows (1: time in s at the end of the chirp, so Data(1,end) is the capture's
//            total time, as the Hawkeye authors' HawkeyeSuperResolution.m reads it; 2: RX channel
//            number; both ignored on reading), then the N_s samples of one chirp;
//   columns: one per RX channel and chirp, 4 columns (RX1..RX4) per chirp, chirps in time order;
//            `chirps` consecutive chirps (the scenario radar's N) make one interrogation, more
//            interrogations follow (trials).
// Values: double (single and integer classes are read too), real as the board's ADC delivers them
// or complex. Optional scalars, written by tagforge and checked against the scenario's radar when
// present: fStrt, fStop (Hz), TRampUp (s), fs (Hz), N, NrChn; `tagforge_scale` (sqrt(W) per unit;
// default 1). tagforge writes the values as ADC-like numbers: the IF in sqrt(W) divided by the power
// of two that puts the largest |re| or |im| at or below 2048 (a 12-bit range), so scaling back is exact.
#include <matio.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "readout/capture/capture.h"

namespace tagforge::readout {

namespace {

void quietLog(int, char*) {}

void initMatio() {
  static const bool once = [] {
    Mat_LogInitFunc("tagforge", quietLog);
    return true;
  }();
  (void)once;
}

struct MatCloser {
  mat_t* m;
  ~MatCloser() {
    if (m) Mat_Close(m);
  }
};
struct VarFree {
  matvar_t* v;
  ~VarFree() {
    if (v) Mat_VarFree(v);
  }
};

// Element i of a numeric array as double (real part pointer p of the given class).
double element(const void* p, matio_classes cls, size_t i) {
  switch (cls) {
    case MAT_C_DOUBLE: return static_cast<const double*>(p)[i];
    case MAT_C_SINGLE: return static_cast<const float*>(p)[i];
    case MAT_C_INT16: return static_cast<const int16_t*>(p)[i];
    case MAT_C_INT32: return static_cast<const int32_t*>(p)[i];
    case MAT_C_UINT16: return static_cast<const uint16_t*>(p)[i];
    case MAT_C_INT8: return static_cast<const int8_t*>(p)[i];
    default: return 0.0;
  }
}

bool numericClass(matio_classes c) {
  return c == MAT_C_DOUBLE || c == MAT_C_SINGLE || c == MAT_C_INT16 || c == MAT_C_INT32 || c == MAT_C_UINT16 || c == MAT_C_INT8;
}

std::optional<double> scalar(mat_t* m, const char* name, const std::string& path) {
  Mat_Rewind(m);
  matvar_t* v = Mat_VarRead(m, name);
  if (!v) return std::nullopt;
  VarFree vf{v};
  if (!numericClass(v->class_type) || v->isComplex || v->rank != 2 || v->dims[0] * v->dims[1] != 1 || !v->data)
    throw InputError(path, name, "expected a real numeric scalar");
  return element(v->data, v->class_type, 0);
}

}  // namespace

CaptureCube readTinyradCapture(const std::string& path, const FskRadar& radar) {
  initMatio();
  if (!std::filesystem::exists(path)) throw InputError(path, "", "the capture does not exist");
  mat_t* m = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!m) throw InputError(path, "", "not a MAT-file libmatio can read (EVAL-TINYRAD captures are MATLAB v5/v7/v7.3 MAT-files)");
  MatCloser mc{m};
  const int ns = radar.samplesPerChirp(), N = radar.chirps;
  auto check = [&](const char* name, double want, const char* unit) {
    if (auto v = scalar(m, name, path))
      if (std::abs(*v - want) > 1e-9 * std::max(std::abs(want), 1.0))
        throw InputError(path, name,
                         "the capture says " + std::to_string(*v) + " " + unit + " but the scenario's radar has " +
                             std::to_string(want) + " " + unit);
  };
  check("fStrt", radar.f_start_hz, "Hz");
  check("fStop", radar.f_start_hz + radar.bandwidth_hz, "Hz");
  check("TRampUp", radar.period_s, "s");
  check("fs", radar.sample_rate_hz, "Hz");
  check("N", ns, "samples");
  check("NrChn", kTinyradChannels, "channels");
  const double scale = scalar(m, "tagforge_scale", path).value_or(1.0);
  if (!(scale > 0) || !std::isfinite(scale)) throw InputError(path, "tagforge_scale", "must be > 0");
  Mat_Rewind(m);
  matvar_t* v = Mat_VarRead(m, "Data");
  if (!v) throw InputError(path, "Data", "the MAT-file has no variable \"Data\" (the EVAL-TINYRAD sample matrix)");
  VarFree vf{v};
  if (!numericClass(v->class_type) || v->rank != 2 || !v->data)
    throw InputError(path, "Data", "expected a 2-D numeric matrix (2 header rows + samples) x (4 columns per chirp)");
  const size_t rows = v->dims[0], cols = v->dims[1];
  if (rows != size_t(ns) + 2)
    throw InputError(path, "Data", "has " + std::to_string(rows) + " rows but the radar needs 2 header rows + " + std::to_string(ns) +
                                       " samples per chirp = " + std::to_string(ns + 2));
  const size_t perFrame = size_t(kTinyradChannels) * size_t(N);
  if (cols == 0 || cols % perFrame != 0)
    throw InputError(path, "Data", "has " + std::to_string(cols) + " columns but the radar needs a multiple of 4 RX x " +
                                       std::to_string(N) + " chirps = " + std::to_string(perFrame) + " (one interrogation)");
  if (radar.rx_count > kTinyradChannels)
    throw InputError(path, "Data", "the scenario's radar has " + std::to_string(radar.rx_count) + " receive channels; EVAL-TINYRAD has 4");
  const void* re = v->data;
  const void* im = nullptr;
  if (v->isComplex) {
    const auto* split = static_cast<const mat_complex_split_t*>(v->data);
    re = split->Re;
    im = split->Im;
  }
  CaptureCube c(static_cast<int>(cols / perFrame), N, radar.rx_count, ns);
  c.if_sign = +1;
  c.scale = scale;
  c.real_sampled = !v->isComplex;
  for (int f = 0; f < c.frames; ++f)
    for (int k = 0; k < N; ++k)
      for (int l = 0; l < c.channels; ++l) {
        const size_t col = (size_t(f) * N + size_t(k)) * kTinyradChannels + size_t(l);
        for (int n = 0; n < ns; ++n) {
          const size_t i = col * rows + 2 + size_t(n);
          c.at(f, k, l, n) = cf(static_cast<float>(element(re, v->class_type, i)),
                                im ? static_cast<float>(element(im, v->class_type, i)) : 0.0f);
        }
      }
  return c;
}

void writeTinyradCapture(const std::string& path, const CaptureCube& cube, const FskRadar& radar, bool real) {
  initMatio();
  const int ns = radar.samplesPerChirp(), N = radar.chirps;
  TF_CHECK_EQ(cube.samples, ns);
  TF_CHECK_EQ(cube.chirps, N);
  if (cube.channels > kTinyradChannels)
    throw InputError("--write-capture", "", "the scenario's radar has " + std::to_string(cube.channels) +
                                                " receive channels; an EVAL-TINYRAD capture holds 4");
  const size_t rows = size_t(ns) + 2, cols = size_t(kTinyradChannels) * size_t(N) * size_t(cube.frames);
  std::vector<double> re(rows * cols, 0.0), im(real ? 0 : rows * cols, 0.0);
  double peak = 0.0;
  for (const cf& x : cube.data) peak = std::max({peak, std::abs(double(x.real())), real ? 0.0 : std::abs(double(x.imag()))});
  peak *= cube.scale;
  const double s = peak > 0 ? std::ldexp(1.0, static_cast<int>(std::ceil(std::log2(peak / 2048.0)))) : 1.0;
  const double toUnits = cube.scale / s;
  for (int f = 0; f < cube.frames; ++f)
    for (int k = 0; k < N; ++k)
      for (int l = 0; l < kTinyradChannels; ++l) {
        const size_t col = (size_t(f) * N + size_t(k)) * kTinyradChannels + size_t(l);
        // Row 1: the time (s) at the end of this chirp from the capture's start, so that its last
        // entry is the total time the authors' script reads (Data(1,end)); row 2: the RX channel.
        re[col * rows] = (double(f) * N + k + 1) * radar.period_s;
        re[col * rows + 1] = l + 1;
        if (l >= cube.channels) continue;        // the board's unused channels: zeros
        for (int n = 0; n < ns; ++n) {
          cf x = cube.at(f, k, l, n);
          if (cube.if_sign < 0) x = std::conj(x);
          re[col * rows + 2 + size_t(n)] = double(x.real()) * toUnits;
          if (!real) im[col * rows + 2 + size_t(n)] = double(x.imag()) * toUnits;
        }
      }
  AtomicFile out(path);
  {
    // A fixed header text (libmatio's default carries the creation time): the same input gives
    // the same bytes.
    mat_t* m = Mat_CreateVer(out.tempPath().c_str(), "MATLAB 5.0 MAT-file, written by tagforge simulate", MAT_FT_MAT5);
    if (!m) throw InputError(path, "", "cannot create the MAT-file");
    MatCloser mc{m};
    size_t dims[2] = {rows, cols};
    mat_complex_split_t split{re.data(), im.data()};
    matvar_t* v = Mat_VarCreate("Data", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, real ? static_cast<void*>(re.data()) : &split,
                                real ? 0 : MAT_F_COMPLEX);
    TF_CHECK(v != nullptr);
    const int rc = Mat_VarWrite(m, v, MAT_COMPRESSION_NONE);
    Mat_VarFree(v);
    if (rc != 0) throw InputError(path, "", "cannot write the MAT-file");
    auto put = [&](const char* name, double val) {
      size_t d[2] = {1, 1};
      matvar_t* sv = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, d, &val, 0);
      TF_CHECK(sv != nullptr);
      const int r = Mat_VarWrite(m, sv, MAT_COMPRESSION_NONE);
      Mat_VarFree(sv);
      if (r != 0) throw InputError(path, "", "cannot write the MAT-file");
    };
    put("fStrt", radar.f_start_hz);
    put("fStop", radar.f_start_hz + radar.bandwidth_hz);
    put("TRampUp", radar.period_s);
    put("fs", radar.sample_rate_hz);
    put("N", ns);
    put("NrChn", kTinyradChannels);
    put("tagforge_scale", s);
  }
  out.commit();
}

}  // namespace tagforge::readout
