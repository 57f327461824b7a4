#include "jointkin/marker_trial.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <utility>
#include <vector>

#include "jointkin/error.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {

int MarkerTrial::findMarker(const std::string& label) const {
    for (int m = 0; m < markerCount(); ++m)
        if (labels[m] == label) return m;
    return -1;
}

const std::vector<double>* MarkerTrial::findParameter(const std::string& name) const {
    for (const auto& [key, values] : parameters)
        if (text::equalsIgnoringCase(key, name)) return &values;
    return nullptr;
}

double MarkerTrial::findSampleRate() const {
    return std::isfinite(rate_hz) ? rate_hz : findTimeStepRate();
}

namespace {

// The steps t[f + 1] - t[f] of a regularly sampled trial take few distinct
// values: each time is rounded to the spacing of doubles near it, so a step
// is the true one plus or minus a few of those spacings, a handful of values
// per power of two of t. They are counted here in a small open-addressing
// table, in one pass and without a copy of the steps; the median is then read
// off the counts in value order. The result is the value a sort of the steps
// puts at that rank, so it equals the partial sort below. nullopt when the
// steps have more distinct values than the table holds (jittered times) or a
// NaN, which have no order to count in.
class StepCounter {
  public:
    std::optional<double> findMedian(const double* t, size_t steps) {
        for (size_t f = 0; f < steps; ++f) {
            const double step = t[f + 1] - t[f];
            if (step == lastStep_) {  // most steps repeat the one before
                ++counts_[last_];
                continue;
            }
            if (std::isnan(step) || !add(step)) return std::nullopt;
        }
        std::vector<std::pair<double, size_t>> sorted;
        for (size_t i = 0; i < kSlots; ++i)
            if (counts_[i] > 0) sorted.emplace_back(steps_[i], counts_[i]);
        std::sort(sorted.begin(), sorted.end());
        // The value a sort of the steps puts at `rank`.
        auto valueAt = [&](size_t rank) {
            size_t seen = 0;
            for (const auto& [value, count] : sorted) {
                seen += count;
                if (rank < seen) return value;
            }
            return sorted.back().first;  // not reached: rank < steps
        };
        const size_t half = steps / 2;
        return steps % 2 == 0 ? (valueAt(half) + valueAt(half - 1)) / 2 : valueAt(half);
    }

  private:
    static constexpr size_t kSlots = 256;     // a power of two
    static constexpr size_t kMaxValues = 96;  // keeps probe sequences short

    // Counts `step` in its slot; false when the table is full.
    bool add(double step) {
        std::uint64_t bits;
        std::memcpy(&bits, &step, sizeof bits);
        for (size_t i = (bits * 0x9E3779B97F4A7C15ull) >> 56;; i = (i + 1) % kSlots) {
            if (counts_[i] > 0 && steps_[i] == step) {
                ++counts_[i];
            } else if (counts_[i] == 0) {
                if (++values_ > kMaxValues) return false;
                steps_[i] = step;
                counts_[i] = 1;
            } else {
                continue;
            }
            last_ = i;
            lastStep_ = step;
            return true;
        }
    }

    std::array<double, kSlots> steps_{};
    std::array<size_t, kSlots> counts_{};
    size_t values_ = 0, last_ = 0;
    double lastStep_ = kNaN;  // equal to no step
};

}  // namespace

double MarkerTrial::findTimeStepRate() const {
    if (time_s.size() < 2) return kNaN;
    const size_t steps = time_s.size() - 1;
    std::optional<double> median_s = StepCounter().findMedian(time_s.data(), steps);
    if (!median_s) {
        std::vector<double> steps_s(steps);
        for (size_t f = 0; f < steps; ++f) steps_s[f] = time_s[f + 1] - time_s[f];
        const size_t half = steps / 2;
        std::nth_element(steps_s.begin(), steps_s.begin() + static_cast<long>(half), steps_s.end());
        median_s = steps_s[half];
        if (steps % 2 == 0) {
            const double below =
                *std::max_element(steps_s.begin(), steps_s.begin() + static_cast<long>(half));
            median_s = (*median_s + below) / 2;
        }
    }
    return *median_s > 0 ? 1 / *median_s : kNaN;
}

void MarkerTrial::addMarker(const std::string& label, Eigen::Matrix3Xd positions_m) {
    if (findMarker(label) >= 0)
        throw Error({sourceFile, 0, label, -1}, "marker appears twice in the trial");
    if (positions_m.cols() != frameCount())
        throw Error({sourceFile, 0, label, -1}, "marker has " + std::to_string(positions_m.cols()) +
                                                    " frames, the trial has " +
                                                    std::to_string(frameCount()));
    labels.push_back(label);
    positions.push_back(std::move(positions_m));
}

MarkerTrial calcStaticMean(const MarkerTrial& trial) {
    MarkerTrial mean;
    mean.sourceFile = trial.sourceFile;
    mean.fileUnit = trial.fileUnit;
    mean.unitSource = trial.unitSource;
    mean.parameters = trial.parameters;
    mean.nonMarkerPoints = trial.nonMarkerPoints;
    mean.rate_hz = trial.rate_hz;
    mean.rateSource = trial.rateSource;
    double timeSum = 0;
    for (double t : trial.time_s) timeSum += t;
    const long frames = trial.frameCount();
    mean.time_s = {frames > 0 ? timeSum / static_cast<double>(frames) : 0.0};
    for (int m = 0; m < trial.markerCount(); ++m) {
        const Eigen::Matrix3Xd& p = trial.positions[m];
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        long count = 0;
        for (long f = 0; f < p.cols(); ++f) {
            if (p.col(f).array().isNaN().any()) continue;
            sum += p.col(f);
            ++count;
        }
        Eigen::Matrix3Xd one(3, 1);
        one.col(0) = count > 0 ? Eigen::Vector3d(sum / static_cast<double>(count))
                               : Eigen::Vector3d(kNaN, kNaN, kNaN);
        mean.addMarker(trial.labels[m], std::move(one));
    }
    return mean;
}

}  // namespace jointkin
