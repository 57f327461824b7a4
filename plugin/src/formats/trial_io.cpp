// Picks the trial reader by file extension.
#include "jointkin/trial_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "jointkin/c3d_reader.h"
#include "jointkin/error.h"

namespace jointkin {

MarkerTrial readTrial(const std::string& path, const TrialReadOptions& options) {
    std::string extension = std::filesystem::path(path).extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (extension == ".mat") return readMatTrial(path, options);
    if (extension == ".trc") return readTrcTrial(path, options);
    if (extension == ".c3d") return readC3dTrial(path, options);
    if (extension == ".csv") return readCsvTrial(path, options);
    const std::string shown = extension.empty() ? "no extension" : "'" + extension + "'";
    throw Error({path, 0, "", -1},
                "unsupported trial file type (" + shown +
                    "); supported extensions are .c3d, .csv, .mat and .trc (any case)");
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
