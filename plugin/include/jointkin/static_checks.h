// Checks of a static trial against the model before calibration.
// Metres, lab frame (Gcs).
#pragma once

#include "jointkin/marker_trial.h"
#include "jointkin/model.h"

namespace jointkin {

/// Plausible human lengths, metres: a distance outside these ranges means the
/// file was read in the wrong unit (mm taken for m or the other way round).
constexpr double kMinClusterEdge_m = 0.005;  ///< two markers of one cluster
constexpr double kMaxClusterEdge_m = 1.5;
constexpr double kMinPrimaryAxis_m = 0.05;  ///< primary axis of an anatomical frame
constexpr double kMaxPrimaryAxis_m = 1.5;

/// Catches a unit mix-up before it turns into wrong angles. For each segment
/// of `model`, every distance between two of its technical-frame markers
/// must lie in [kMinClusterEdge_m, kMaxClusterEdge_m] and the length of its
/// anatomical primary axis (from -> to; markers or landmarks, the latter
/// evaluated as midpoints as calibration does) in [kMinPrimaryAxis_m,
/// kMaxPrimaryAxis_m]. A trial of several frames is reduced by
/// calcStaticMean() first. Absent or NaN points are skipped: calibration
/// reports them. Throws one Error naming the static file and, per offending
/// segment, the two points, the distance in metres, the unit the file was
/// read as and the unit that would make it plausible, e.g.
/// "412 m between KJC and ASIS: the file was read as m (...); is it in mm?".
void checkLengthPlausibility(const Model& model, const MarkerTrial& staticTrial);

}  // namespace jointkin
