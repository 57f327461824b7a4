// Checks and summaries of marker trials, and the transformations applied once
// at import: what `jointkin inspect` reports and what a run verifies before
// it calibrates. Nothing here prints. Metres and seconds, lab frame (Gcs).
#pragma once

#include <SimTKcommon.h>

#include <optional>
#include <string>
#include <vector>

#include "jointkin/marker_trial.h"
#include "jointkin/model.h"
#include "jointkin/units.h"

namespace jointkin {

// ---- file formats ---------------------------------------------------------

/// The trial formats readTrial() knows, by extension.
enum class TrialFormat { Unknown, C3d, Trc, Csv, Mat };

/// The format of `path` from its extension (case-insensitive).
TrialFormat findTrialFormat(const std::string& path);
/// "C3D", "OpenSim TRC", "CSV (wide)", "MATLAB .mat", "unknown".
const char* toString(TrialFormat format);
/// False for formats that have no place for a unit (CSV): their unit always
/// comes from TrialReadOptions. C3D, TRC and .mat may declare one.
bool canDeclareUnit(TrialFormat format);

// ---- summary --------------------------------------------------------------

/// What a trial holds, for a person to check before a run.
struct TrialSummary {
    std::string sourceFile;
    TrialFormat format = TrialFormat::Unknown;
    std::vector<std::string> labels;
    long frameCount = 0;
    /// 1 / median of the time steps, Hz: robust to a few dropped frames.
    /// NaN with fewer than 2 frames.
    double rate_hz = 0;
    double firstTime_s = 0, lastTime_s = 0;  ///< NaN without frames
    LengthUnit fileUnit = LengthUnit::Metre;
    std::string unitSource;
    std::vector<long> missingSamples;  ///< per label: frames where the marker is NaN
};

TrialSummary calcTrialSummary(const MarkerTrial& trial);

// ---- static trial checks ----------------------------------------------------

/// How much one marker moves in a trial that should be still.
struct MarkerSpread {
    std::string label;
    double rms_m = 0;      ///< RMS distance of the samples from their mean, metres
    double max_m = 0;      ///< largest such distance, metres
    long validFrames = 0;  ///< samples that are not NaN; rms_m and max_m are NaN when 0
};

/// Per marker, in trial.labels order: the RMS and the maximum distance of its
/// samples from their NaN-aware mean (the position calcStaticMean() uses).
/// Missing samples are ignored. One frame gives 0 and 0.
std::vector<MarkerSpread> calcStaticSpread(const MarkerTrial& trial);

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

// ---- export -----------------------------------------------------------------

/// Writes `trial` as a wide CSV readable by readCsvTrial() with unit mm:
/// header `time,<m>_X,<m>_Y,<m>_Z,...`, time in seconds, coordinates in mm,
/// both with 17 significant digits; a NaN coordinate is an empty field.
/// Every coordinate that a millimetre reader can produce (any trial read from
/// a file in mm) reads back bit for bit; other values within one ulp.
/// Throws Error naming `path` when it cannot be written or a label holds a
/// line break.
void writeTrialCsv(const MarkerTrial& trial, const std::string& path);

// ---- lab axes ---------------------------------------------------------------

/// Rotates every sample once at import: p_New = R_NewOld * p_Old, so after
/// the call the trial is expressed in the new lab frame. NaN samples stay NaN
/// (in all three coordinates). A permutation with signs (parseLabAxes) moves
/// the values exactly.
void applyLabRotation(MarkerTrial& trial, const SimTK::Rotation& R_NewOld);

/// R_NewOld from a lab-axes spec: three comma-separated old axes with
/// optional signs giving the new X, Y and Z, e.g. "x,-z,y" (new X = old x,
/// new Y = -old z, new Z = old y); blanks and case are ignored. Presets:
/// "z-up" (identity) and "y-up" (X forward, Y up, Z right, as in OpenSim) =
/// "x,-z,y". Returns nullopt for a malformed spec, a repeated axis or a
/// left-handed result (a mirror, not a rotation), so the caller can name its
/// file.
std::optional<SimTK::Rotation> parseLabAxes(const std::string& spec);

}  // namespace jointkin
