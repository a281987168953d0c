#pragma once
// The range-FFT baseline (MilliSign Eq. 8-9): windowed, zero-padded FFT of every sequence,
// power averaged over sequences, peaks -> SpectralPoints with per-column complex amplitudes.
//
// | key (JSON) | field      | unit | default | valid range                               |
// |------------|------------|------|---------|-------------------------------------------|
// | window     | window     | -    | "hann"  | "rect" | "hann" | "hamming" | "blackman"  |
// | zero_pad   | zero_pad   | -    | 4       | 1 .. 64 (FFT size = zero_pad * samples, next power of 2) |
// | threshold  | threshold  | dB   | 15 dB   | peaks this far above the median bin power |
// | chirps_used| chirps_used| -    | 1       | 1 .. chirps                               |
#include <string>
#include <vector>

#include "readout/if_cube.h"
#include "readout/spectral.h"

namespace tagforge::readout {

enum class Window { Rect, Hann, Hamming, Blackman };

struct RangeFftParams {
  Window window = Window::Hann;
  int zero_pad = 4;
  double threshold_db = 15.0;
  int chirps_used = 1;
};

// Window coefficients (symmetric), length n.
std::vector<double> windowCoefficients(Window w, int n);

// Mean power spectrum over all sequences of the cube, FFT size nfft; bin b is frequency b / nfft
// cycles per sample (wrapped to [-0.5, 0.5) by the caller). Normalised so that a tone of complex
// amplitude a exactly on a bin gives |a|^2 at that bin (coherent window gain removed).
std::vector<double> rangeProfile(const IfCube& cube, const RangeFftParams& params, int* nfft = nullptr);

// Local maxima of the profile above the threshold, each with its per-column complex amplitude
// (the windowed FFT value at the peak bin of each column, gain-normalised, like rangeProfile),
// frequency refined by parabolic interpolation of the log power, radius 1. Sorted by power,
// strongest first. The median and the local-maximum test run over all nfft (circular) bins.
std::vector<SpectralPoint> fftPoints(const IfCube& cube, const RangeFftParams& params);

}  // namespace tagforge::readout
