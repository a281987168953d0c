#pragma once
// Shared by table.cpp and manifest.cpp: the derived uncertainties and the common keys.
#include <string>

#include "readout/calibrate/calibrate.h"

namespace tagforge::readout::calibrate::detail {

// Agresti-Coull spread of a detection rate p over n frames, plus the model's own over M frames.
double detectionSigma(double p, int n, int model_frames);
// Half-normal spread of a mean |error| e over n frames, plus the model's own over M frames.
double meanAbsErrorSigma(double e, int n, int model_frames);
void checkPose(const Pose& p, const std::string& file, const std::string& where);
// "pose": [r, theta, phi] and the optional "boresight_offset": [e, h] of a measurement or capture.
// range_only (fsk): "pose": [r], the tag on the radar's boresight.
void readPose(ObjectReader& m, Pose& pose, bool range_only = false);
// The fsk data set's scenario: one radar, one tag; the base profile from its radar.
void checkFskScenario(Dataset& d);
// An object given inline or as a file name relative to `file`.
Json loadObjectOrFile(const Json& v, const std::string& file, const std::string& pointer, std::string* from);
// engine, tag / scenario, radar, snr_metric, model.
void readCommon(ObjectReader& r, Dataset& d, const TableOptions& opt);

}  // namespace tagforge::readout::calibrate::detail
