// Importing a trial: the steps every trial passes through between its file
// and the kinematics, in one declared order, recorded on the result.
// Metres and seconds; the lab frame is the model's (Gcs) after the lab-axes
// step.
//
// The order (importTrial):
//   1. read       the file's reader, which applies the unit rule and converts
//                 to metres (trial_io.h: importTrial(path, ...) reads, then
//                 calls the importTrial below)
//   2. lab_axes   applyLabRotation(R_LabFile)
//   3. marker_map applyMarkerMap(markerMap)
//   4. gap_fill   fillGaps (signal.h), when processing.gapFillMaxFrames > 0
//   5. lowpass    applyLowpass (signal.h), when processing.lowpassCutoff_hz > 0
//                 and the trial has more than one frame
// Adding a step: a field in ImportSpec, the function here or in signal.h, and
// one line in importTrial() (trials/trial_import.cpp).
#pragma once

#include <SimTKcommon.h>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/marker_trial.h"
#include "jointkin/units.h"

namespace jointkin {

/// File label -> model marker name, applied to every trial at import.
using MarkerMap = std::vector<std::pair<std::string, std::string>>;

/// Optional signal processing of a trial after import, in this order.
struct ProcessingSpec {
    long gapFillMaxFrames = 0;    ///< 0: no gap filling
    double lowpassCutoff_hz = 0;  ///< 0: no filtering
    int lowpassOrder = 4;
};

/// How to import one trial file.
struct ImportSpec {
    /// Unit for files that declare none (TrialReadOptions::unit), and where
    /// it was given, for messages.
    std::optional<LengthUnit> unit;
    std::string unitSource = "setup";
    SimTK::Rotation R_LabFile;  ///< rotates the file's lab axes into the model's lab
    MarkerMap markerMap;        ///< one map: mergeMarkerMaps() of several
    ProcessingSpec processing;
    int readThreads = 1;            ///< TrialReadOptions::threads
    std::optional<double> rate_hz;  ///< TrialReadOptions::rate_hz (<Input rate_hz>)
    ErrorContext rateWhere;         ///< where the setup gives it
};

/// A trial after import, with what was done to it.
struct ImportedTrial {
    MarkerTrial trial;
    /// The steps applied, in order: "read", "lab_axes", "marker_map",
    /// "gap_fill", "lowpass".
    std::vector<std::string> steps;
    /// Numeric notes of the signal steps, stored with the trial's results:
    /// gap_fill_max_frames, gap_fill_frames_filled, gap_fill_frames_left;
    /// lowpass_cutoff_hz, lowpass_order, lowpass_rate_hz,
    /// lowpass_frames_unfiltered. Empty when neither step ran.
    std::vector<std::pair<std::string, double>> processing;
};

/// Something the user should know that does not stop the import.
using ImportWarning = std::function<void(const std::string& message)>;

/// Steps 2 to 5 of the order above on a trial already read (step 1), which
/// is recorded as "read". The sample rate of the low-pass is
/// MarkerTrial::findSampleRate() of the trial as it enters that step. Warns
/// (when `warn` is set) about valid frames left unfiltered in runs too short
/// to filter. Throws Error for a marker map that gives two markers one name
/// and for processing arguments the filter refuses.
ImportedTrial importTrial(MarkerTrial trial, const ImportSpec& spec, const ImportWarning& warn);

/// Renames the labels of `trial` by `map` (file label -> model name). Throws
/// Error naming the trial file if two labels end up with the same name.
void applyMarkerMap(MarkerTrial& trial, const MarkerMap& map);

/// One map that renames as applying `first` and then `then` does: each label
/// becomes then(first(label)), a map leaving a label it does not name as it
/// is. (A label both maps name is renamed by `first`; `then` sees the new
/// name.) applyMarkerMap() with it throws exactly when applying the two in
/// turn would.
MarkerMap mergeMarkerMaps(const MarkerMap& first, const MarkerMap& then);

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
