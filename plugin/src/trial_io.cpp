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
    const std::string shown = extension.empty() ? "no extension" : "'" + extension + "'";
    throw Error({path, 0, "", -1},
                "unsupported trial file type (" + shown +
                    "); supported extensions are .c3d, .mat and .trc (any case)");
}

}  // namespace jointkin
