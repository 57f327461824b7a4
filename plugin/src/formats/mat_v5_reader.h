// The v5 (matio) half of readMatTrial, for the mapped reader
// (mat_mapped_trial.cpp) too.
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "jointkin/marker_trial.h"
#include "jointkin/trial_io.h"

namespace jointkin {

/// One sample of a marker variable as the reader stores it: each coordinate
/// times `scale` (metres per file unit), then NaN in all three if any is NaN.
/// The reader and the mapped reader both store samples through this, so
/// they give the same bits.
inline void storeMarkerSample(double x, double y, double z, double scale, double& px, double& py,
                              double& pz) {
    const double sx = x * scale, sy = y * scale, sz = z * scale;
    const bool missing = std::isnan(sx) || std::isnan(sy) || std::isnan(sz);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    px = missing ? nan : sx;
    py = missing ? nan : sy;
    pz = missing ? nan : sz;
}

class MappedFile;

/// readMatTrial() of a v5 file that checkMatFileLayout() has passed. Without
/// `readPositions` every check is made and everything is read but the marker
/// data: `labels` lists the markers (sorted by name, as readMatTrial() adds
/// them) and `positions` stays empty. `mappedTime`, when not empty, is the
/// `time` variable's doubles where the mapped file stores them: the trial's
/// time_s is that column, read in place, when the count is the variable's,
/// and is read from the file otherwise. With `file` (the file's bytes, read
/// or mapped) a file whose variables are all stored the plain way
/// (uncompressed; doubles as miDOUBLE; ASCII text) is read from there, with
/// no system call when it is in a buffer; any other file is read by matio.
/// Both give the same trial, and the same errors.
MarkerTrial readMatV5Trial(const std::string& path, const TrialReadOptions& options,
                           bool readPositions, const TimeColumn& mappedTime = {},
                           const MappedFile* file = nullptr);

}  // namespace jointkin
