// What a marker trial holds and how still a static trial is: what `jointkin
// inspect` reports and what a run warns about before it calibrates. Nothing
// here prints. Metres and seconds, lab frame (Gcs).
#pragma once

#include <string>
#include <vector>

#include "jointkin/marker_trial.h"
#include "jointkin/units.h"

namespace jointkin {

/// What a trial holds, for a person to check before a run. The file format
/// is the reader's business: findTrialFormat(sourceFile) in trial_io.h.
struct TrialSummary {
    std::string sourceFile;
    std::vector<std::string> labels;
    long frameCount = 0;
    /// MarkerTrial::findSampleRate(), Hz: the rate the file declares, else
    /// 1 / median of the time steps; NaN with fewer than 2 frames and no
    /// declared rate.
    double rate_hz = 0;
    std::string rateSource;  ///< MarkerTrial::rateSource: "DataRate", "time column", ...
    double firstTime_s = 0, lastTime_s = 0;  ///< NaN without frames
    LengthUnit fileUnit = LengthUnit::Metre;
    std::string unitSource;
    std::vector<long> missingSamples;  ///< per label: frames where the marker is NaN
};

/// Cost: one pass over every sample (the missing counts).
TrialSummary calcTrialSummary(const MarkerTrial& trial);

/// How much one marker moves in a trial that should be still.
struct MarkerSpread {
    std::string label;
    double rms_m = 0;      ///< RMS distance of the samples from their mean, metres
    double max_m = 0;      ///< largest such distance, metres
    long validFrames = 0;  ///< samples that are not NaN; rms_m and max_m are NaN when 0
};

/// Per marker, in trial.labels order: the RMS and the maximum distance of its
/// samples from their NaN-aware mean (the position calcStaticMean() uses).
/// Missing samples are ignored. One frame gives 0 and 0.
std::vector<MarkerSpread> calcStaticSpread(const MarkerTrial& trial);

}  // namespace jointkin
