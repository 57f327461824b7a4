#include "formats/mat_variables.h"

#include "jointkin/error.h"

namespace jointkin {

size_t checkMatFrameCounts(const std::string& path,
                           const std::map<std::string, size_t>& markerFrames,
                           std::optional<size_t> timeSamples) {
    if (markerFrames.empty())
        throw Error({path, 0, "", -1}, "no marker variables (double N x 3 matrices) in the file");
    const auto& [firstName, frameCount] = *markerFrames.begin();
    ErrorCollector problems;
    for (const auto& [name, frames] : markerFrames)
        if (frames != frameCount)
            problems.add({path, 0, name, -1}, "has " + std::to_string(frames) +
                                                  " frames, marker '" + firstName + "' has " +
                                                  std::to_string(frameCount));
    if (timeSamples && *timeSamples != frameCount)
        problems.add({path, 0, "time", -1}, "has " + std::to_string(*timeSamples) +
                                                " samples, the markers have " +
                                                std::to_string(frameCount) + " frames");
    if (!timeSamples && frameCount != 1)
        problems.add({path, 0, "time", -1},
                     "missing; it may be left out only for a single-frame trial, this one has " +
                         std::to_string(frameCount) + " frames");
    problems.throwIfAny();
    return frameCount;
}

}  // namespace jointkin
