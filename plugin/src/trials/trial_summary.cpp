// Trial summaries and the spread of a static trial.
#include "jointkin/trial_summary.h"

#include <algorithm>
#include <cmath>

#include "support/numbers.h"

namespace jointkin {

TrialSummary calcTrialSummary(const MarkerTrial& trial) {
    TrialSummary s;
    s.sourceFile = trial.sourceFile;
    s.labels = trial.labels;
    s.frameCount = trial.frameCount();
    s.fileUnit = trial.fileUnit;
    s.unitSource = trial.unitSource;
    s.firstTime_s = trial.time_s.empty() ? kNaN : trial.time_s.front();
    s.lastTime_s = trial.time_s.empty() ? kNaN : trial.time_s.back();
    s.rate_hz = trial.findSampleRate();
    s.rateSource = trial.rateSource;
    for (const Eigen::Matrix3Xd& p : trial.positions) {
        long missing = 0;
        for (Eigen::Index f = 0; f < p.cols(); ++f) missing += p.col(f).hasNaN() ? 1 : 0;
        s.missingSamples.push_back(missing);
    }
    return s;
}

std::vector<MarkerSpread> calcStaticSpread(const MarkerTrial& trial) {
    std::vector<MarkerSpread> spreads;
    for (int m = 0; m < trial.markerCount(); ++m) {
        const Eigen::Matrix3Xd& p = trial.positions[m];
        MarkerSpread s;
        s.label = trial.labels[m];
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (Eigen::Index f = 0; f < p.cols(); ++f) {
            if (p.col(f).hasNaN()) continue;
            sum += p.col(f);
            ++s.validFrames;
        }
        if (s.validFrames == 0) {
            s.rms_m = s.max_m = kNaN;
            spreads.push_back(s);
            continue;
        }
        const Eigen::Vector3d mean = sum / static_cast<double>(s.validFrames);
        double sumSquares = 0;
        for (Eigen::Index f = 0; f < p.cols(); ++f) {
            if (p.col(f).hasNaN()) continue;
            const double d2 = (p.col(f) - mean).squaredNorm();
            sumSquares += d2;
            s.max_m = std::max(s.max_m, std::sqrt(d2));
        }
        s.rms_m = std::sqrt(sumSquares / static_cast<double>(s.validFrames));
        spreads.push_back(s);
    }
    return spreads;
}

}  // namespace jointkin
