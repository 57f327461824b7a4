// Checks of a static trial against the model before calibration, and of
// each dynamic trial against the static one: lengths that only a unit mix-up
// (or another subject) explains.
#include "jointkin/static_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/units.h"

namespace jointkin {
namespace {

// "%.3g" of a length: "412", "0.00053".
std::string formatLength(double value_m) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", value_m);
    return text;
}

// A point of the static posture (metres, Gcs): a landmark (midpoint or
// weighted point of earlier points, as calibration evaluates it) or a marker. Landmarks shadow
// markers, as in calibration. nullopt when the point or a part of it is absent or NaN.
class StaticPoints {
  public:
    StaticPoints(const Model& model, const MarkerTrial& trial) : model_(model), trial_(trial) {
        for (const LandmarkDef& l : model.landmarks) {
            // Midpoints and weighted points only: the others (offsets in a
            // segment frame, hip regressions) need calibration; distances to
            // them are not checked here.
            const bool weighted = l.kind == LandmarkDef::Kind::WeightedPoint;
            if (l.points.empty() || (l.kind != LandmarkDef::Kind::Midpoint && !weighted)) {
                landmarks_.push_back(std::nullopt);
                continue;
            }
            std::optional<SimTK::Vec3> sum = SimTK::Vec3(0);
            for (size_t k = 0; k < l.points.size(); ++k) {
                const std::optional<SimTK::Vec3> point = find(l.points[k]);
                if (!point) {
                    sum.reset();
                    break;
                }
                *sum +=
                    (weighted ? l.weights[k] : 1.0 / static_cast<double>(l.points.size())) * *point;
            }
            landmarks_.push_back(sum);
        }
    }

    std::optional<SimTK::Vec3> find(const std::string& name) const {
        const int l = model_.findLandmark(name);
        if (l >= 0 && l < static_cast<int>(landmarks_.size())) return landmarks_[l];
        const int m = trial_.findMarker(name);
        if (m < 0 || trial_.positions[m].cols() < 1) return std::nullopt;
        const Eigen::Vector3d p = trial_.positions[m].col(0);
        if (!p.allFinite()) return std::nullopt;
        return SimTK::Vec3(p.x(), p.y(), p.z());
    }

  private:
    const Model& model_;
    const MarkerTrial& trial_;
    std::vector<std::optional<SimTK::Vec3>> landmarks_;
};

// The unit other than `readAs` that would put `distance_m` inside [lo, hi],
// the one closest to the middle of the range (on a log scale) if several do.
std::optional<LengthUnit> findLikelyUnit(double distance_m, LengthUnit readAs, double lo,
                                         double hi) {
    std::optional<LengthUnit> best;
    double bestScore = std::numeric_limits<double>::infinity();
    const double middle = std::sqrt(lo * hi);
    for (LengthUnit u : {LengthUnit::Millimetre, LengthUnit::Centimetre, LengthUnit::Metre}) {
        if (u == readAs) continue;
        const double scaled_m = distance_m * metresPer(u) / metresPer(readAs);
        if (!(scaled_m >= lo && scaled_m <= hi)) continue;
        const double score = std::abs(std::log(scaled_m / middle));
        if (score < bestScore) best = u, bestScore = score;
    }
    return best;
}

// One distance that is outside its plausible range.
struct Implausible {
    std::string from, to, role;
    double distance_m, lo, hi;
};

std::string describeUnitSource(const std::string& source) {
    if (source == "file") return "declared by the file";
    if (source.empty()) return "unit source unknown";
    return "given by " + source;
}

// A marker's positions in the sampled frames, read once for all its pairs:
// in a mapped trial each position is three reads of its own (a system call
// each), and a cluster of n markers puts every marker in n - 1 pairs.
class SampledPositions {
  public:
    SampledPositions(const MarkerColumnsSource& markers, const std::vector<long>& frames)
        : markers_(markers), frames_(frames) {}

    const std::vector<Eigen::Vector3d>& of(int marker) {
        auto [it, added] = positions_.try_emplace(marker);
        if (added)
            for (long f : frames_) {
                Eigen::Vector3d& p = it->second.emplace_back();
                markers_.fillColumns(marker, f, 1, &p[0], &p[1], &p[2]);
            }
        return it->second;
    }

  private:
    const MarkerColumnsSource& markers_;
    const std::vector<long>& frames_;
    std::map<int, std::vector<Eigen::Vector3d>> positions_;
};

// Median of the distance between two markers over the sampled frames (their
// SampledPositions), NaN when no sampled frame has both.
double findMedianDistance(const std::vector<Eigen::Vector3d>& a,
                          const std::vector<Eigen::Vector3d>& b) {
    std::vector<double> distances_m;
    for (size_t k = 0; k < a.size(); ++k) {
        const double d = (a[k] - b[k]).norm();
        if (std::isfinite(d)) distances_m.push_back(d);
    }
    if (distances_m.empty()) return std::nan("");
    const auto middle = distances_m.begin() + static_cast<long>(distances_m.size() / 2);
    std::nth_element(distances_m.begin(), middle, distances_m.end());
    return *middle;
}

bool isWithinClusterTolerance(double distance_m, double static_m) {
    return std::abs(distance_m - static_m) <=
           kClusterDistanceTolerance_m + kClusterDistanceTolerance_rel * static_m;
}

}  // namespace

void checkLengthPlausibility(const Model& model, const MarkerTrial& staticTrial) {
    if (staticTrial.frameCount() == 0) return;  // calibration reports an empty trial
    const MarkerTrial posture =
        staticTrial.frameCount() == 1 ? staticTrial : calcStaticMean(staticTrial);
    const StaticPoints points(model, posture);
    ErrorCollector problems;
    for (const SegmentDef& segment : model.segments) {
        std::vector<Implausible> found;
        const auto check = [&](const std::string& a, const std::string& b, const std::string& role,
                               double lo, double hi) {
            const std::optional<SimTK::Vec3> pa = points.find(a), pb = points.find(b);
            if (!pa || !pb) return;
            const double d = (*pb - *pa).norm();
            if (!(d >= lo && d <= hi)) found.push_back({a, b, role, d, lo, hi});
        };
        const AxisDef& primary = segment.anatomical.primary;
        check(primary.from, primary.to,
              std::string("anatomical primary axis ") + toChar(primary.label), kMinPrimaryAxis_m,
              kMaxPrimaryAxis_m);
        if (segment.technical) {
            const std::vector<std::string>& cluster = segment.technical->markerNames();
            for (size_t i = 0; i < cluster.size(); ++i)
                for (size_t j = i + 1; j < cluster.size(); ++j)
                    check(cluster[i], cluster[j], "technical-frame cluster", kMinClusterEdge_m,
                          kMaxClusterEdge_m);
        }
        if (found.empty()) continue;
        const Implausible& first = found.front();
        const LengthUnit readAs = posture.fileUnit;
        const std::optional<LengthUnit> likely =
            findLikelyUnit(first.distance_m, readAs, first.lo, first.hi);
        std::string what = formatLength(first.distance_m) + " m between " + first.from + " and " +
                           first.to + " (" + first.role + "; a human one spans " +
                           formatLength(first.lo) + " m to " + formatLength(first.hi) +
                           " m): the file was read as " + toString(readAs) + " (" +
                           describeUnitSource(posture.unitSource) + ")";
        what += likely ? std::string("; is it in ") + toString(*likely) + "?"
                       : std::string(
                             "; no unit (mm, cm, m) makes it a human length: check "
                             "the labels of these points");
        if (found.size() > 1)
            what += " (" + std::to_string(found.size() - 1) + " more distance" +
                    (found.size() > 2 ? "s" : "") + " of this segment are implausible too)";
        problems.add({posture.sourceFile, 0, "segment '" + segment.name + "'", -1}, what);
    }
    problems.throwIfAny();
}

void checkClusterDistances(const Model& model, const MarkerTrial& staticTrial,
                           const MarkerTrial& trial) {
    checkClusterDistances(model, staticTrial, MarkerTrialColumns(trial));
}

void checkClusterDistances(const Model& model, const MarkerTrial& staticTrial,
                           const MarkerColumnsSource& markers) {
    const MarkerTrial& trial = markers.getTrial();
    if (staticTrial.frameCount() == 0 || trial.frameCount() == 0) return;
    const MarkerTrial posture =
        staticTrial.frameCount() == 1 ? staticTrial : calcStaticMean(staticTrial);
    std::vector<long> frames;
    const long n = trial.frameCount(), samples = std::min(n, kClusterDistanceSamples);
    for (long k = 0; k < samples; ++k)
        frames.push_back(samples == 1 ? 0 : k * (n - 1) / (samples - 1));
    ErrorCollector problems;
    SampledPositions sampled(markers, frames);
    for (const SegmentDef& segment : model.segments) {
        if (!segment.technical) continue;
        const std::vector<std::string>& cluster = segment.technical->markerNames();
        int offending = 0;
        std::string what;
        for (size_t i = 0; i < cluster.size(); ++i)
            for (size_t j = i + 1; j < cluster.size(); ++j) {
                const int si = posture.findMarker(cluster[i]), sj = posture.findMarker(cluster[j]);
                const int di = trial.findMarker(cluster[i]), dj = trial.findMarker(cluster[j]);
                if (si < 0 || sj < 0 || di < 0 || dj < 0) continue;
                const double static_m =
                    (posture.positions[si].col(0) - posture.positions[sj].col(0)).norm();
                const double distance_m = findMedianDistance(sampled.of(di), sampled.of(dj));
                if (!std::isfinite(static_m) || !std::isfinite(distance_m) ||
                    isWithinClusterTolerance(distance_m, static_m))
                    continue;
                if (offending++ > 0) continue;
                std::optional<LengthUnit> likely;
                for (LengthUnit u :
                     {LengthUnit::Millimetre, LengthUnit::Centimetre, LengthUnit::Metre})
                    if (u != trial.fileUnit &&
                        isWithinClusterTolerance(
                            distance_m * metresPer(u) / metresPer(trial.fileUnit), static_m))
                        likely = u;
                what = cluster[i] + " to " + cluster[j] + " is " + formatLength(distance_m) +
                       " m (median of " + std::to_string(frames.size()) + " sampled frames), " +
                       formatLength(static_m) + " m in the static trial " + posture.sourceFile +
                       ": ";
                what += likely ? std::string("looks like ") + toString(*likely) + " read as " +
                                     toString(trial.fileUnit) + " (the trial's unit was " +
                                     describeUnitSource(trial.unitSource) + ")"
                               : std::string(
                                     "not a unit error (no factor of 10, 100 or 1000 "
                                     "explains it): a trial of another subject, or "
                                     "relabelled markers?");
            }
        if (offending == 0) continue;
        if (offending > 1)
            what += " (" + std::to_string(offending - 1) + " more distance" +
                    (offending > 2 ? "s" : "") + " of this segment differ too)";
        problems.add({trial.sourceFile, 0, "segment '" + segment.name + "'", -1}, what);
    }
    problems.throwIfAny();
}

}  // namespace jointkin
