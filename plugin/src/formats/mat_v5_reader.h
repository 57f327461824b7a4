// The v5 (matio) half of readMatTrial, for the mapped reader
// (mat_mapped_trial.cpp) too.
#pragma once

#include <string>

#include "jointkin/marker_trial.h"
#include "jointkin/trial_io.h"

namespace jointkin {

/// readMatTrial() of a v5 file that checkMatFileLayout() has passed. Without
/// `readPositions` every check is made and everything is read but the marker
/// data: `labels` lists the markers (sorted by name, as readMatTrial() adds
/// them) and `positions` stays empty. `mappedTime`, when given, holds the
/// `time` variable's `mappedTimeCount` doubles as the file stores them (the
/// mapped file): they are copied from there instead of read through matio,
/// when the count is the variable's.
MarkerTrial readMatV5Trial(const std::string& path, const TrialReadOptions& options,
                           bool readPositions, const double* mappedTime = nullptr,
                           size_t mappedTimeCount = 0);

}  // namespace jointkin
