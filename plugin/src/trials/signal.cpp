// Gap filling (local natural cubic splines) and the zero-lag Butterworth
// low-pass (second-order sections, forward and backward).
#include "jointkin/signal.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#include "jointkin/error.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {
namespace {

constexpr int kMaxButterworthOrder = 8;

bool isSampleValid(const Eigen::Matrix3Xd& p, long f) {
    return std::isfinite(p(0, f)) && std::isfinite(p(1, f)) && std::isfinite(p(2, f));
}

using text::formatNumber;

/// A maximal run of frames [begin, end) that are all valid or all missing.
struct FrameRun {
    long begin = 0, end = 0;
    long size() const { return end - begin; }
};

/// The runs of valid frames of one marker, in frame order.
std::vector<FrameRun> findValidRuns(const Eigen::Matrix3Xd& p) {
    std::vector<FrameRun> runs;
    const long n = p.cols();
    long f = 0;
    while (f < n) {
        while (f < n && !isSampleValid(p, f)) ++f;
        if (f == n) break;
        FrameRun run{f, f};
        while (f < n && isSampleValid(p, f)) ++f;
        run.end = f;
        runs.push_back(run);
    }
    return runs;
}

// --- Natural cubic spline ----------------------------------------------------

/// x, y, z at the knots of one gap's spline, one column per knot (on the stack).
using KnotMatrix =
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, 2 * kGapSplineKnotsPerSide>;

/// Second derivatives M of the natural cubic spline through (x[i], y[i]),
/// M[0] = M[n-1] = 0: the tridiagonal system
///   h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1]
///     = 6 ((y[i+1] - y[i]) / h[i] - (y[i] - y[i-1]) / h[i-1])
/// (Burden & Faires, Numerical Analysis, 9th ed., Sec. 3.5, Algorithm 3.4),
/// solved by the Thomas algorithm; it is strictly diagonally dominant, so no
/// pivoting is needed. Three right-hand sides (x, y, z) share the matrix.
void calcNaturalSplineMoments(const std::vector<double>& x, const KnotMatrix& y,
                              KnotMatrix& moments) {
    const long n = static_cast<long>(x.size());
    assert(n <= 2 * kGapSplineKnotsPerSide);
    moments.setZero(3, n);
    if (n < 3) return;
    const long m = n - 2;  // unknowns M[1] .. M[n-2]
    std::array<double, 2 * kGapSplineKnotsPerSide> upper{};
    KnotMatrix rhs(3, m);
    double prevUpper = 0;
    Eigen::Vector3d prevRhs = Eigen::Vector3d::Zero();
    for (long i = 1; i <= m; ++i) {
        const double hLeft = x[i] - x[i - 1], hRight = x[i + 1] - x[i];
        const Eigen::Vector3d r =
            6 * ((y.col(i + 1) - y.col(i)) / hRight - (y.col(i) - y.col(i - 1)) / hLeft);
        const double diag = 2 * (hLeft + hRight) - hLeft * prevUpper;
        upper[i - 1] = hRight / diag;
        rhs.col(i - 1) = (r - hLeft * prevRhs) / diag;
        prevUpper = upper[i - 1];
        prevRhs = rhs.col(i - 1);
    }
    moments.col(m) = rhs.col(m - 1);
    for (long i = m - 1; i >= 1; --i)
        moments.col(i) = rhs.col(i - 1) - upper[i - 1] * moments.col(i + 1);
}

/// The spline on [x[i], x[i+1]] at t.
Eigen::Vector3d evaluateSpline(const std::vector<double>& x, const KnotMatrix& y,
                               const KnotMatrix& moments, long i, double t) {
    const double h = x[i + 1] - x[i];
    const double left = x[i + 1] - t, right = t - x[i];
    return moments.col(i) * (left * left * left / (6 * h)) +
           moments.col(i + 1) * (right * right * right / (6 * h)) +
           (y.col(i) / h - moments.col(i) * (h / 6)) * left +
           (y.col(i + 1) / h - moments.col(i + 1) * (h / 6)) * right;
}

// --- Butterworth design and filtering ----------------------------------------

void checkLowpassArguments(const std::string& file, double cutoff_hz, int order, double rate_hz) {
    ErrorCollector errors;
    if (!(std::isfinite(rate_hz) && rate_hz > 0))
        errors.add({file, 0, "rate_hz", -1},
                   "sample rate must be a positive number, got " + formatNumber(rate_hz));
    else if (!(std::isfinite(cutoff_hz) && cutoff_hz > 0 && cutoff_hz < rate_hz / 2))
        errors.add({file, 0, "cutoff_hz", -1},
                   "cutoff must lie strictly between 0 and half the sample rate (" +
                       formatNumber(rate_hz / 2) + " Hz), got " + formatNumber(cutoff_hz));
    if (order < 1 || order > kMaxButterworthOrder)
        errors.add({file, 0, "order", -1}, "filter order must be 1 to " +
                                               std::to_string(kMaxButterworthOrder) + ", got " +
                                               std::to_string(order));
    errors.throwIfAny();
}

/// State of each section (transposed direct form II) when a constant 1 has
/// been fed to the cascade for ever: section input u (the product of the 0 Hz
/// gains before it), output g u with g its own 0 Hz gain, and
///   z2 = (b2 - a2 g) u,  z1 = (b1 - a1 g) u + z2.
/// This is what scipy.signal.sosfilt_zi solves for.
std::vector<Eigen::Vector2d> calcSteadyStates(const std::vector<SecondOrderSection>& sections) {
    std::vector<Eigen::Vector2d> states;
    double input = 1;
    for (const SecondOrderSection& s : sections) {
        const double gain = (s.b0 + s.b1 + s.b2) / (1 + s.a1 + s.a2);
        const double z2 = (s.b2 - s.a2 * gain) * input;
        states.emplace_back((s.b1 - s.a1 * gain) * input + z2, z2);
        input *= gain;
    }
    return states;
}

/// Runs the cascade in place over the columns of `data` (x, y, z of one
/// sample per column), forward or backward, in transposed direct form II as
/// scipy.signal.sosfilt, each section starting from `steady` scaled by the
/// first sample the pass sees. Backward equals reverse, filter, reverse. The
/// three coordinates are independent recursions run side by side.
void runSections(const std::vector<SecondOrderSection>& sections,
                 const std::vector<Eigen::Vector2d>& steady, bool forward,
                 Eigen::Ref<Eigen::Matrix3Xd> data) {
    const Eigen::Index n = data.cols();
    const Eigen::Vector3d start = data.col(forward ? 0 : n - 1);
    for (std::size_t k = 0; k < sections.size(); ++k) {
        const SecondOrderSection& s = sections[k];
        double z1[3], z2[3];
        for (int c = 0; c < 3; ++c) {
            z1[c] = steady[k](0) * start(c);
            z2[c] = steady[k](1) * start(c);
        }
        for (Eigen::Index j = 0; j < n; ++j) {
            double* value = data.col(forward ? j : n - 1 - j).data();
            for (int c = 0; c < 3; ++c) {
                const double x = value[c];
                const double y = s.b0 * x + z1[c];
                z1[c] = s.b1 * x - s.a1 * y + z2[c];
                z2[c] = s.b2 * x - s.a2 * y;
                value[c] = y;
            }
        }
    }
}

/// Forward-backward filter of the run `x` (3 x n) in place, after odd
/// extension by `pad` samples at each end; `buffer` is scratch space.
void filterRunTwice(const std::vector<SecondOrderSection>& sections,
                    const std::vector<Eigen::Vector2d>& steady, Eigen::Ref<Eigen::Matrix3Xd> x,
                    Eigen::Index pad, std::vector<double>& buffer) {
    const Eigen::Index n = x.cols();
    assert(pad >= 0 && pad < n);
    buffer.resize(static_cast<std::size_t>(3 * (n + 2 * pad)));
    Eigen::Map<Eigen::Matrix3Xd> padded(buffer.data(), 3, n + 2 * pad);
    for (Eigen::Index k = 0; k < pad; ++k) {
        padded.col(pad - 1 - k) = 2 * x.col(0) - x.col(k + 1);
        padded.col(pad + n + k) = 2 * x.col(n - 1) - x.col(n - 2 - k);
    }
    padded.middleCols(pad, n) = x;
    runSections(sections, steady, true, padded);
    runSections(sections, steady, false, padded);
    x = padded.middleCols(pad, n);
}

}  // namespace

// --- Gap filling ---------------------------------------------------------------

MarkerGapFill GapFillReport::calcTotal() const {
    MarkerGapFill total;
    total.label = "all";
    for (const MarkerGapFill& m : markers) {
        total.gapsFilled += m.gapsFilled;
        total.framesFilled += m.framesFilled;
        total.gapsLeft += m.gapsLeft;
        total.framesLeft += m.framesLeft;
    }
    return total;
}

GapFillReport fillGaps(MarkerTrial& trial, long maxGapFrames) {
    if (maxGapFrames < 0)
        throw Error({trial.sourceFile, 0, "maxGapFrames", -1},
                    "the longest gap to fill must be 0 or more frames, got " +
                        std::to_string(maxGapFrames));
    GapFillReport report;
    report.maxGapFrames = maxGapFrames;
    for (int m = 0; m < trial.markerCount(); ++m) {
        Eigen::Matrix3Xd& p = trial.positions[m];
        const long frames = p.cols();
        MarkerGapFill counts;
        counts.label = trial.labels[m];

        // Valid frames, and for each the first and last valid index of its
        // "segment": valid frames joined by gaps that will be filled.
        std::vector<long> valid;
        for (long f = 0; f < frames; ++f)
            if (isSampleValid(p, f)) valid.push_back(f);
        const long nValid = static_cast<long>(valid.size());
        std::vector<long> segmentFirst(valid.size()), segmentLast(valid.size());
        for (long j = 0; j < nValid; ++j) {
            const bool joined = j > 0 && valid[j] - valid[j - 1] - 1 <= maxGapFrames;
            segmentFirst[j] = joined ? segmentFirst[j - 1] : j;
        }
        for (long j = nValid - 1; j >= 0; --j) {
            const bool joined = j + 1 < nValid && valid[j + 1] - valid[j] - 1 <= maxGapFrames;
            segmentLast[j] = joined ? segmentLast[j + 1] : j;
        }

        // Gaps at the ends, or everything when the marker is never seen.
        const long leading = nValid > 0 ? valid.front() : frames;
        const long trailing = nValid > 0 ? frames - 1 - valid.back() : 0;
        for (const long gap : {leading, trailing})
            if (gap > 0) {
                ++counts.gapsLeft;
                counts.framesLeft += gap;
            }

        // Interior gaps, between valid[j] and valid[j + 1]. Knots are frames
        // valid on input and fills go to missing frames only, so no spline
        // sees another's fill.
        std::vector<double> knots;
        KnotMatrix values, moments;
        for (long j = 0; j + 1 < nValid; ++j) {
            const long gap = valid[j + 1] - valid[j] - 1;
            if (gap == 0) continue;
            if (gap > maxGapFrames) {
                ++counts.gapsLeft;
                counts.framesLeft += gap;
                continue;
            }
            const long first = std::max(j - (kGapSplineKnotsPerSide - 1), segmentFirst[j]);
            const long last = std::min(j + kGapSplineKnotsPerSide, segmentLast[j + 1]);
            const long n = last - first + 1;
            knots.resize(static_cast<std::size_t>(n));
            values.resize(3, n);
            for (long k = 0; k < n; ++k) {
                knots[k] = static_cast<double>(valid[first + k]);
                values.col(k) = p.col(valid[first + k]);
            }
            calcNaturalSplineMoments(knots, values, moments);
            for (long f = valid[j] + 1; f < valid[j + 1]; ++f)
                p.col(f) =
                    evaluateSpline(knots, values, moments, j - first, static_cast<double>(f));
            ++counts.gapsFilled;
            counts.framesFilled += gap;
        }
        // Samples left missing become NaN in all three coordinates.
        for (long f = 0; f < frames; ++f)
            if (!isSampleValid(p, f)) p.col(f).setConstant(kNaN);
        report.markers.push_back(std::move(counts));
    }
    return report;
}

// --- Butterworth -----------------------------------------------------------------

std::vector<SecondOrderSection> calcButterworthSections(double cutoff_hz, int order,
                                                        double rate_hz) {
    checkLowpassArguments("", cutoff_hz, order, rate_hz);
    // Bilinear transform s = (1/K) (z - 1)/(z + 1) of the normalised analog
    // prototype, with K = tan(pi fc / fs) so the cutoff lands at fc exactly
    // (pre-warping; Oppenheim & Schafer, Discrete-Time Signal Processing,
    // 3rd ed., Sec. 7.2.2). Prototype pole pairs s^2 + 2 sin(theta_k) s + 1,
    // theta_k = pi (2k - 1) / (2 order), k = 1 .. order/2, and s + 1 for an
    // odd order. A pair maps to
    //   K^2 (1 + 2 z^-1 + z^-2) / (d + 2 (K^2 - 1) z^-1 + (1 - 2 sin(theta_k) K + K^2) z^-2),
    // d = 1 + 2 sin(theta_k) K + K^2, normalised here to a0 = 1.
    const double warped = std::tan(kPi * cutoff_hz / rate_hz);
    const double k2 = warped * warped;
    std::vector<SecondOrderSection> sections;
    for (int k = 1; k <= order / 2; ++k) {
        const double damping = std::sin(kPi * (2 * k - 1) / (2.0 * order));
        const double d = 1 + 2 * damping * warped + k2;
        SecondOrderSection s;
        s.b0 = k2 / d;
        s.b1 = 2 * k2 / d;
        s.b2 = k2 / d;
        s.a1 = 2 * (k2 - 1) / d;
        s.a2 = (1 - 2 * damping * warped + k2) / d;
        sections.push_back(s);
    }
    if (order % 2 == 1) {
        // K (1 + z^-1) / ((1 + K) + (K - 1) z^-1)
        SecondOrderSection s;
        s.b0 = warped / (1 + warped);
        s.b1 = s.b0;
        s.a1 = (warped - 1) / (warped + 1);
        sections.push_back(s);
    }
    return sections;
}

int findLowpassPadFrames(int order) {
    return 3 * (order + 1);
}

int findMinLowpassRunFrames(int order) {
    return 3 * order + 1;
}

MarkerLowpass LowpassReport::calcTotal() const {
    MarkerLowpass total;
    total.label = "all";
    for (const MarkerLowpass& m : markers) {
        total.runsFiltered += m.runsFiltered;
        total.runsReducedPadding += m.runsReducedPadding;
        total.runsUnfiltered += m.runsUnfiltered;
        total.framesUnfiltered += m.framesUnfiltered;
    }
    return total;
}

LowpassReport applyLowpass(MarkerTrial& trial, double cutoff_hz, int order, double rate_hz) {
    checkLowpassArguments(trial.sourceFile, cutoff_hz, order, rate_hz);
    const std::vector<SecondOrderSection> sections =
        calcButterworthSections(cutoff_hz, order, rate_hz);
    const std::vector<Eigen::Vector2d> steady = calcSteadyStates(sections);
    LowpassReport report;
    report.padFrames = findLowpassPadFrames(order);
    report.minRunFrames = findMinLowpassRunFrames(order);
    std::vector<double> buffer;
    for (int m = 0; m < trial.markerCount(); ++m) {
        Eigen::Matrix3Xd& p = trial.positions[m];
        MarkerLowpass counts;
        counts.label = trial.labels[m];
        for (const FrameRun& run : findValidRuns(p)) {
            const long n = run.size();
            if (n < report.minRunFrames) {
                ++counts.runsUnfiltered;
                counts.framesUnfiltered += n;
                continue;
            }
            // scipy needs more samples than padlen; shorter runs get less.
            const long pad = std::min<long>(report.padFrames, n - 1);
            if (pad < report.padFrames) ++counts.runsReducedPadding;
            ++counts.runsFiltered;
            filterRunTwice(sections, steady, p.middleCols(run.begin, n), pad, buffer);
        }
        report.markers.push_back(std::move(counts));
    }
    return report;
}

}  // namespace jointkin
