// What the v5 (matio) and v7.3 (HDF5) readers of .mat trials share once they
// have listed a file's variables.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>

namespace jointkin {

/// The frame count N of a .mat trial from its variables: `markerFrames`
/// (marker name -> rows) and `timeSamples` (the elements of `time`, nullopt
/// without one). Every marker must have the rows of the first by name, `time`
/// N samples, and `time` may be absent only when N is 1. Throws one Error
/// naming `path` and every offending variable, or "no marker variables" when
/// `markerFrames` is empty.
size_t checkMatFrameCounts(const std::string& path,
                           const std::map<std::string, size_t>& markerFrames,
                           std::optional<size_t> timeSamples);

}  // namespace jointkin
