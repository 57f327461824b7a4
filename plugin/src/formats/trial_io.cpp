// The table of trial formats, dispatch by extension, importing a file and
// the unit rule.
#include "jointkin/trial_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "jointkin/error.h"
#include "support/text.h"

namespace jointkin {

const std::vector<TrialFormatInfo>& trialFormats() {
    // One row a format: extensions, name, declares its unit, where the rate
    // comes from, reader, writer (or nullptr), details for help texts.
    // clang-format off
    static const std::vector<TrialFormatInfo> formats = {
        {{".c3d"}, "C3D", true, "POINT:RATE", readC3dTrial, nullptr,
         "Intel, DEC and SGI; integer and float storage"},
        {{".csv"}, "CSV (wide)", false, "time column", readCsvTrial, writeTrialCsv,
         "time,<m>_X,<m>_Y,<m>_Z; no units of its own"},
        {{".mat"}, "MATLAB .mat", true, "rate variable, else time variable", readMatTrial, nullptr,
         "v5 or v7.3: one N x 3 variable per marker, and time"},
        {{".trc"}, "OpenSim TRC", true, "DataRate (else CameraRate, else Time column)",
         readTrcTrial, nullptr, ""},
    };
    // clang-format on
    return formats;
}

const TrialFormatInfo* findTrialFormat(const std::string& path) {
    const std::string extension = text::toLower(std::filesystem::path(path).extension().string());
    for (const TrialFormatInfo& format : trialFormats())
        for (const std::string& e : format.extensions)
            if (e == extension) return &format;
    return nullptr;
}

std::string describeTrialFormats() {
    std::string text;
    for (const TrialFormatInfo& format : trialFormats()) {
        std::string extensions;
        for (const std::string& e : format.extensions)
            extensions += (extensions.empty() ? "" : ", ") + e;
        text += (text.empty() ? "" : ", ") + format.name + " (" + extensions + ")";
    }
    return text;
}

void applySetupRate(const TrialReadOptions& options, MarkerTrial& trial) {
    if (!options.rate_hz) return;
    const double setup_hz = *options.rate_hz;
    if (trial.rateSource != "time column" && !trial.rateSource.empty()) {
        if (!(std::abs(trial.rate_hz - setup_hz) <= 1e-9 * setup_hz))
            throw Error(options.rateWhere,
                        "gives " + text::formatNumber(setup_hz) + " Hz, but " + trial.sourceFile +
                            " declares " + text::formatNumber(trial.rate_hz) + " Hz (" +
                            trial.rateSource + "); remove rate_hz or fix the file");
        return;
    }
    resolveTrialRate(DeclaredRate{setup_hz, "setup rate_hz", options.rateWhere,
                                  "the setup gives " + trial.sourceFile},
                     trial.timeResolution_s, trial);
}

MarkerTrial readTrial(const std::string& path, const TrialReadOptions& options) {
    if (const TrialFormatInfo* format = findTrialFormat(path)) {
        MarkerTrial trial = format->read(path, options);
        applySetupRate(options, trial);
        return trial;
    }
    std::vector<std::string> known;
    for (const TrialFormatInfo& format : trialFormats())
        known.insert(known.end(), format.extensions.begin(), format.extensions.end());
    std::string list;
    for (size_t k = 0; k < known.size(); ++k)
        list += (k == 0 ? "" : k + 1 == known.size() ? " and " : ", ") + known[k];
    const std::string extension = std::filesystem::path(path).extension().string();
    const std::string shown = extension.empty() ? "no extension" : "'" + extension + "'";
    throw Error({path, 0, "", -1}, "unsupported trial file type (" + shown +
                                       "); supported extensions are " + list + " (any case)");
}

ImportedTrial importTrial(const std::string& path, const ImportSpec& spec,
                          const ImportWarning& warn) {
    TrialReadOptions options;
    options.unit = spec.unit;
    options.unitSource = spec.unitSource;
    options.threads = spec.readThreads;
    options.rate_hz = spec.rate_hz;
    options.rateWhere = spec.rateWhere;
    return importTrial(readTrial(path, options), spec, warn);
}

void resolveTrialUnit(const std::optional<std::string>& declared, const TrialReadOptions& options,
                      const ErrorContext& where, MarkerTrial& trial) {
    if (declared) {
        const std::optional<LengthUnit> fileUnit = parseLengthUnit(*declared);
        if (!fileUnit)
            throw Error(where, "unknown length unit '" + *declared + "' (expected mm, cm or m)");
        if (options.unit && *options.unit != *fileUnit)
            throw Error(where, std::string("the file declares '") + toString(*fileUnit) +
                                   "' but the " + options.unitSource + " gives '" +
                                   toString(*options.unit) + "'");
        trial.fileUnit = *fileUnit;
        trial.unitSource = "file";
        return;
    }
    if (!options.unit)
        throw Error(where,
                    "the file declares no units; the setup or the command line must give them "
                    "(--units mm|cm|m)");
    trial.fileUnit = *options.unit;
    trial.unitSource = options.unitSource;
}

Error makeTimeOrderError(const ErrorContext& where, const std::string& time,
                         const std::string& previousPlace, const std::string& previous) {
    return Error(where, "time " + time + " s does not increase (" + previousPlace + " has " +
                            previous + " s)");
}

void resolveTrialRate(const std::optional<DeclaredRate>& declared, double timeResolution_s,
                      MarkerTrial& trial) {
    const TimeColumn& t = trial.time_s;
    trial.timeResolution_s = timeResolution_s;
    for (size_t f = 1; f < t.size(); ++f)
        if (!(t[f] > t[f - 1]))
            throw makeTimeOrderError({trial.sourceFile, 0, "time", static_cast<long>(f)},
                                     text::formatNumber(t[f]), "frame " + std::to_string(f - 1),
                                     text::formatNumber(t[f - 1]));
    const double column_hz = trial.findTimeStepRate();
    trial.rate_hz = column_hz;
    trial.rateSource = std::isnan(column_hz) ? "" : "time column";
    if (!declared) return;
    const double rate_hz = declared->rate_hz;
    if (!(std::isfinite(rate_hz) && rate_hz > 0))
        throw Error(declared->where,
                    "is " + text::formatNumber(rate_hz) + ", expected a positive frame rate in Hz");
    if (!std::isnan(column_hz)) {
        const double step_s = 1 / column_hz, declaredStep_s = 1 / rate_hz;
        // Printed steps are whole units of the resolution: floor or ceil of
        // the true step, so strictly less than one unit from it. 1 ppm of the
        // step covers binary rounding where the resolution is finer.
        const double tolerance_s = std::max(timeResolution_s * (1 - 1e-6), 1e-6 * declaredStep_s);
        if (!(std::abs(step_s - declaredStep_s) <= tolerance_s))
            throw Error(declared->where, declared->claim + " " + text::formatNumber(rate_hz) +
                                             " Hz but its time column steps by " +
                                             text::formatNumber(step_s) + " s (median), " +
                                             text::formatNumber(column_hz) +
                                             " Hz; they must agree to less than the time's "
                                             "resolution (" +
                                             text::formatNumber(timeResolution_s) + " s)");
    }
    trial.rate_hz = rate_hz;
    trial.rateSource = declared->source;
}

}  // namespace jointkin
