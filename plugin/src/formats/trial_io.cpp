// The table of trial formats, dispatch by extension, importing a file and
// the unit rule.
#include "jointkin/trial_io.h"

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
        {{".mat"}, "MATLAB .mat", true, "time variable", readMatTrial, nullptr,
         "v5 or v7.3: one N x 3 variable per marker, and time"},
        {{".trc"}, "OpenSim TRC", true, "Time column", readTrcTrial, nullptr, ""},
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

MarkerTrial readTrial(const std::string& path, const TrialReadOptions& options) {
    if (const TrialFormatInfo* format = findTrialFormat(path)) return format->read(path, options);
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

}  // namespace jointkin
