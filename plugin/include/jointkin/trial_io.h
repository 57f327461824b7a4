// Reading marker trials from files. One reader per format, one row per
// format in trialFormats(); readTrial() picks the row by the file extension.
// Every reader converts to metres on input.
//
// Adding a format: one new file in plugin/src/formats/ defining its readXxxTrial
// (declared below) and one row in trialFormats() (formats/trial_io.cpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/marker_trial.h"
#include "jointkin/trial_import.h"
#include "jointkin/units.h"

namespace jointkin {

struct TrialReadOptions {
    /// Unit of the coordinates when the file does not say (e.g. .mat without a
    /// `units` variable). If the file does declare a unit and this is set to a
    /// different one, reading fails: a silent override hides mm/m mix-ups.
    std::optional<LengthUnit> unit;
    std::string unitSource = "setup";  ///< how `unit` was chosen, for messages
    /// Threads a reader may use for a large file (the .mat reader reads the
    /// markers of an uncompressed v5 file on as many); the result is the same.
    int threads = 1;
    /// The setup's <Input rate_hz>: the rate of a file that declares none,
    /// checked against its time column as a declared rate is; a file that
    /// declares another rate is an Error naming both. rateWhere locates it.
    std::optional<double> rate_hz;
    ErrorContext rateWhere;
};

/// The unit rule every reader follows. `declared` is the file's own unit text
/// (nullopt if the file has none); `where` locates it for messages. The file's
/// declaration wins; options.unit fills in when the file is silent; a file and
/// an option that disagree, unknown text, or neither is an Error. Sets
/// trial.fileUnit and trial.unitSource.
void resolveTrialUnit(const std::optional<std::string>& declared, const TrialReadOptions& options,
                      const ErrorContext& where, MarkerTrial& trial);

/// A sample rate a file declares, for resolveTrialRate.
struct DeclaredRate {
    double rate_hz = 0;
    std::string source;  ///< its name in the file: "DataRate", "POINT:RATE", "rate variable"
    ErrorContext where;  ///< where the file declares it, for messages
    std::string claim = "the file declares";  ///< who gives it, for messages
};

/// The rate rule every reader follows, once time_s is read. Time must
/// increase strictly (an Error naming the file and the frame, the text of
/// makeTimeOrderError). A declared rate must be finite and positive and agree
/// with the time column: |median step - 1 / rate| must be less than
/// `timeResolution_s`, one unit of the last printed decimal of the times (a
/// printed step is the true one rounded down or up to whole units; 0 for
/// binary times), or at most 1 ppm of the step where that is more (binary
/// rounding); otherwise an Error at declared->where naming both rates. Sets
/// trial.rate_hz and trial.rateSource: the declared rate, else 1 / the
/// median step ("time column"), else NaN (a single frame and no declaration).
void resolveTrialRate(const std::optional<DeclaredRate>& declared, double timeResolution_s,
                      MarkerTrial& trial);

/// The setup's rate (options.rate_hz, if set) on a trial its reader read:
/// it must equal a rate the file declares (else an Error at
/// options.rateWhere naming both), or stands for the declaration a file
/// without one lacks (resolveTrialRate, source "setup rate_hz"). readTrial
/// does this; a reader called directly does not.
void applySetupRate(const TrialReadOptions& options, MarkerTrial& trial);

/// The error every reader gives for a time that does not increase strictly:
/// "time <time> s does not increase (<previousPlace> has <previous> s)".
/// `time` and `previous` as the file prints them; `previousPlace` is "line 7"
/// for a text format, "frame 6" otherwise.
Error makeTimeOrderError(const ErrorContext& where, const std::string& time,
                         const std::string& previousPlace, const std::string& previous);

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

/// A C3D file (c3d_reader.h) as a MarkerTrial in metres. The unit comes from
/// POINT:UNITS (options.unit if the file has none; a different options.unit
/// is an error). time_s[f] = (firstFrame - 1 + f) / rate. Labels lose their
/// subject prefix unless the file holds several subjects; an empty label
/// becomes "point<N>" (1-based). Duplicate labels throw Error naming both points.
MarkerTrial readC3dTrial(const std::string& path, const TrialReadOptions& options);

/// Writes `trial` as a wide CSV readable by readCsvTrial() with unit mm:
/// header `time,<m>_X,<m>_Y,<m>_Z,...`, time in seconds, coordinates in mm,
/// both with 17 significant digits; a NaN coordinate is an empty field.
/// Every coordinate that a millimetre reader can produce (any trial read from
/// a file in mm) reads back bit for bit; other values within one ulp.
/// Throws Error naming `path` when it cannot be written or a label holds a
/// line break.
void writeTrialCsv(const MarkerTrial& trial, const std::string& path);

// ---- the format table -----------------------------------------------------

/// One trial file format: a row of trialFormats().
struct TrialFormatInfo {
    std::vector<std::string> extensions;  ///< lower case with the dot: {".c3d"}
    std::string name;                     ///< for people: "C3D", "OpenSim TRC"
    /// False for formats that have no place for a unit (CSV): their unit
    /// always comes from TrialReadOptions.
    bool canDeclareUnit = false;
    /// Where the frame times come from, for people: "POINT:RATE", "Time column".
    std::string rateSource;
    MarkerTrial (*read)(const std::string& path, const TrialReadOptions& options) = nullptr;
    /// Writes a trial that `read` reads back; nullptr when jointkin cannot
    /// write the format.
    void (*write)(const MarkerTrial& trial, const std::string& path) = nullptr;
    /// For help texts: what of the format is read, e.g. "v5 or v7.3".
    std::string details;
};

/// Every format readTrial() knows, in the order help texts list them.
const std::vector<TrialFormatInfo>& trialFormats();

/// The row whose extension `path` has (case-insensitive), or nullptr.
const TrialFormatInfo* findTrialFormat(const std::string& path);

/// The formats for a help text: "C3D (.c3d), OpenSim TRC (.trc), ...".
std::string describeTrialFormats();

/// Reads `path` with the reader of its format (findTrialFormat). Throws Error
/// naming the file for an extension no format has.
MarkerTrial readTrial(const std::string& path, const TrialReadOptions& options);

/// Imports the trial file `path` in the order of trial_import.h: reads it
/// (readTrial, with spec.unit for a file that declares none), then
/// importTrial(trial, spec, warn). Throws Error as the reader and the steps do.
ImportedTrial importTrial(const std::string& path, const ImportSpec& spec,
                          const ImportWarning& warn);

}  // namespace jointkin
