#include "jointkin/marker_trial.h"

#include <algorithm>
#include <cmath>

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

double MarkerTrial::findTimeStepRate() const {
    if (time_s.size() < 2) return kNaN;
    std::vector<double> steps_s(time_s.size() - 1);
    for (size_t f = 0; f + 1 < time_s.size(); ++f) steps_s[f] = time_s[f + 1] - time_s[f];
    const size_t half = steps_s.size() / 2;
    std::nth_element(steps_s.begin(), steps_s.begin() + static_cast<long>(half), steps_s.end());
    double median_s = steps_s[half];
    if (steps_s.size() % 2 == 0) {
        const double below =
            *std::max_element(steps_s.begin(), steps_s.begin() + static_cast<long>(half));
        median_s = (median_s + below) / 2;
    }
    return median_s > 0 ? 1 / median_s : kNaN;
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
