// Reading marker trials from files. One reader per format; readTrial() picks
// one by the file extension. Every reader converts to metres on input.
#pragma once

#include <optional>
#include <string>

#include "jointkin/error.h"
#include "jointkin/marker_trial.h"
#include "jointkin/units.h"

namespace jointkin {

struct TrialReadOptions {
    /// Unit of the coordinates when the file does not say (e.g. .mat without a
    /// `units` variable). If the file does declare a unit and this is set to a
    /// different one, reading fails: a silent override hides mm/m mix-ups.
    std::optional<LengthUnit> unit;
    std::string unitSource = "setup";  ///< how `unit` was chosen, for messages
};

/// The unit rule every reader follows. `declared` is the file's own unit text
/// (nullopt if the file has none); `where` locates it for messages. The file's
/// declaration wins; options.unit fills in when the file is silent; a file and
/// an option that disagree, unknown text, or neither is an Error. Sets
/// trial.fileUnit and trial.unitSource.
void resolveTrialUnit(const std::optional<std::string>& declared, const TrialReadOptions& options,
                      const ErrorContext& where, MarkerTrial& trial);

/// MATLAB .mat, v5 or v7.3 (matio). One variable per marker, 1x3 (static) or
/// Nx3 (dynamic), plus `time` (N x 1 or 1 x N, seconds; may be absent for a
/// single frame) and an optional char variable `units` ("mm", "cm", "m").
MarkerTrial readMatTrial(const std::string& path, const TrialReadOptions& options);

/// OpenSim .trc. Units come from the header; blank or NaN fields are missing.
MarkerTrial readTrcTrial(const std::string& path, const TrialReadOptions& options);

/// Wide CSV, one row per frame: a header `time,<marker>_X,<marker>_Y,<marker>_Z,...`
/// (axis suffix in any case, columns in any order, optional UTF-8 BOM, fields
/// may be double-quoted), then numbers; time in seconds, strictly increasing.
/// A blank or NaN coordinate makes that sample missing (NaN in x, y and z).
/// The file declares no unit: options.unit gives it (an Error otherwise).
/// Throws Error naming the file, the 1-based line and the column for a
/// marker lacking an axis column, a column that is neither `time` nor
/// <name>_X/Y/Z, a duplicate column, a non-numeric field, a row with too many
/// or too few fields, and a time that does not increase.
MarkerTrial readCsvTrial(const std::string& path, const TrialReadOptions& options);

/// Dispatch on the extension (.c3d, .csv, .mat, .trc; case-insensitive).
MarkerTrial readTrial(const std::string& path, const TrialReadOptions& options);

}  // namespace jointkin
