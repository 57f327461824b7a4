// Checks of a static trial against the model before calibration.
// Metres, lab frame (Gcs).
#pragma once

#include "jointkin/marker_columns.h"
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

/// How far a cluster distance of a dynamic trial may be from the static
/// trial's: kClusterDistanceTolerance_m plus kClusterDistanceTolerance_rel of
/// it. A rigid cluster plate keeps its distances within a millimetre; skin
/// under a cluster stretches a few mm, a few per cent (soft-tissue artefact),
/// and the median over the sampled frames takes out brief excursions. A unit
/// error is a factor of 10 to 1000, another subject's clusters differ by tens
/// of per cent.
constexpr double kClusterDistanceTolerance_m = 0.005;
constexpr double kClusterDistanceTolerance_rel = 0.10;
/// Frames of a dynamic trial sampled (evenly spaced) by checkClusterDistances.
constexpr long kClusterDistanceSamples = 64;

/// Catches a dynamic trial in the wrong unit, or of another subject, before
/// it turns into wrong angles. For each segment with a technical frame and
/// each pair of its cluster markers: the median of their distance over
/// kClusterDistanceSamples evenly spaced frames of `trial` (frames where
/// either is NaN skipped) must lie within the tolerance above of their
/// distance in `staticTrial` (reduced by calcStaticMean() when it has
/// several frames). Pairs missing in either trial are skipped. Throws one
/// Error naming the dynamic file and, per offending segment, the two
/// markers, both distances, the static file and the likely cause: a unit
/// ("looks like mm read as m") when a factor of 10, 100 or 1000 brings the
/// distance back within tolerance, else a different cluster (another
/// subject, or relabelled markers). Cost: a few hundred distances, whatever
/// the trial's length.
void checkClusterDistances(const Model& model, const MarkerTrial& staticTrial,
                           const MarkerTrial& trial);
/// The same with the dynamic trial's markers read from `markers` (only the
/// sampled frames are read).
void checkClusterDistances(const Model& model, const MarkerTrial& staticTrial,
                           const MarkerColumnsSource& markers);

}  // namespace jointkin
