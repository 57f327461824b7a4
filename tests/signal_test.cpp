// Gap filling and the zero-lag Butterworth low-pass. Ground truth: the
// analytic bilinear-transform Butterworth response, signals built from known
// sines, and scipy (sosfiltfilt, filtfilt, CubicSpline) as an independent
// reference run through /usr/bin/python3.
#include "jointkin/signal.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

constexpr double kPi = 3.14159265358979323846;
using jointkin::test::kNaN;
constexpr const char* kPython = "/usr/bin/python3";

namespace tol {
/// The designed sections against the closed-form |H|^2: coefficient rounding,
/// amplified near 0 Hz by about 1/K^2 (K = tan(pi cutoff / rate)) because
/// 1 + a1 + a2 is of order K^2 (measured 1.3e-12 at cutoff/rate = 0.005).
constexpr double kDesignResponse = 1e-10;
/// Steady-state amplitude ratio of a filtered sine (fitted over the middle
/// half of a 40 s run) against |H|^2. The issue asks for 1e-3; rounding in
/// the recursion and the fit is far below that (measured 6e-15).
constexpr double kFilteredResponse = 1e-12;
/// Phase of a filtered sine, radians: filtfilt has none, rounding only.
constexpr double kZeroPhase_rad = 1e-9;
/// Our filter against scipy.signal.sosfiltfilt on unit-amplitude data: the
/// same recursion with section order and pairing differing, so rounding only
/// (measured 2e-15).
constexpr double kScipySos = 1e-12;
/// Against scipy.signal.filtfilt with (b, a): the transfer-function form
/// loses digits to cancellation in a high-order polynomial; orders <= 4 only
/// (measured 2e-15 at cutoff/rate = 0.06).
constexpr double kScipyTransferFunction = 1e-10;
/// Our spline against scipy.interpolate.CubicSpline(bc_type="natural") on the
/// same knots: rounding only, metres.
constexpr double kScipySpline_m = 1e-12;
/// Local spline against scipy's spline through all valid samples of the
/// segment: the far-knot influence (see kGapSplineKnotsPerSide), metres.
constexpr double kGlobalSpline_m = 1e-8;
/// Interpolation error of a 0.5 to 3.1 Hz trajectory sampled at 100 Hz
/// (amplitudes 50, 20 and 5 mm): measured 0.02 to 0.03 mm over 5 frames and
/// 0.13 to 0.22 mm over 10 frames depending on the phases (the error grows
/// as gap^4), given with a margin.
constexpr double kFillGap5_m = 0.05e-3;
constexpr double kFillGap10_m = 0.3e-3;
}  // namespace tol

/// |H(f)|^2 of the bilinear-transform Butterworth of `order`: the single-pass
/// power response, which is the magnitude response of filtfilt.
double calcAnalyticPower(double f_hz, double cutoff_hz, int order, double rate_hz) {
    const double ratio = std::tan(kPi * f_hz / rate_hz) / std::tan(kPi * cutoff_hz / rate_hz);
    return 1 / (1 + std::pow(ratio, 2 * order));
}

/// One marker per entry of `columns` (x, y, z rows), frames at `rate_hz`.
MarkerTrial makeTrial(const std::vector<Eigen::Matrix3Xd>& columns, double rate_hz) {
    MarkerTrial trial;
    trial.sourceFile = "synthetic.trc";
    const long frames = columns.empty() ? 0 : columns.front().cols();
    for (long f = 0; f < frames; ++f) trial.time_s.push_back(static_cast<double>(f) / rate_hz);
    for (std::size_t m = 0; m < columns.size(); ++m)
        trial.addMarker("M" + std::to_string(m + 1), columns[m]);
    return trial;
}

/// x = sin, y = cos of `f_hz`, z constant.
Eigen::Matrix3Xd makeSines(double f_hz, double rate_hz, long frames) {
    Eigen::Matrix3Xd p(3, frames);
    for (long k = 0; k < frames; ++k) {
        const double phase = 2 * kPi * f_hz * static_cast<double>(k) / rate_hz;
        p.col(k) << std::sin(phase), std::cos(phase), 0.25;
    }
    return p;
}

/// A smooth trajectory like a marker in gait: three sines, 0.5 to 3.1 Hz,
/// amplitudes 50, 20 and 5 mm, a different phase per coordinate. Metres.
Eigen::Vector3d calcSmoothPosition(double t_s) {
    Eigen::Vector3d p;
    for (int c = 0; c < 3; ++c)
        p(c) = 0.050 * std::sin(2 * kPi * 0.5 * t_s + 0.3 + c) +
               0.020 * std::sin(2 * kPi * 1.3 * t_s + 1.1 + 2 * c) +
               0.005 * std::sin(2 * kPi * 3.1 * t_s + 2.0 + 3 * c) + 0.1 * c;
    return p;
}

Eigen::Matrix3Xd makeSmooth(double rate_hz, long frames) {
    Eigen::Matrix3Xd p(3, frames);
    for (long k = 0; k < frames; ++k)
        p.col(k) = calcSmoothPosition(static_cast<double>(k) / rate_hz);
    return p;
}

/// A broadband test signal: the smooth trajectory plus seeded uniform noise.
Eigen::Matrix3Xd makeNoisy(double rate_hz, long frames, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> noise(-0.01, 0.01);
    Eigen::Matrix3Xd p = makeSmooth(rate_hz, frames);
    for (long k = 0; k < frames; ++k)
        for (int c = 0; c < 3; ++c) p(c, k) += noise(rng);
    return p;
}

void setMissing(Eigen::Matrix3Xd& p, long begin, long end) {
    for (long f = begin; f < end; ++f) p.col(f).setConstant(kNaN);
}

/// Least-squares fit of a sin(w k) + b cos(w k) + c over frames [begin, end).
struct SineFit {
    double amplitude = 0, phase_rad = 0;
};
SineFit fitSine(const Eigen::Matrix3Xd& p, int coordinate, double f_hz, double rate_hz, long begin,
                long end) {
    const long n = end - begin;
    Eigen::MatrixXd design(n, 3);
    Eigen::VectorXd values(n);
    for (long k = 0; k < n; ++k) {
        const double phase = 2 * kPi * f_hz * static_cast<double>(begin + k) / rate_hz;
        design.row(k) << std::sin(phase), std::cos(phase), 1;
        values(k) = p(coordinate, begin + k);
    }
    const Eigen::Vector3d c = design.colPivHouseholderQr().solve(values);
    return {std::hypot(c(0), c(1)), std::atan2(c(1), c(0))};
}

bool isMissing(const Eigen::Matrix3Xd& p, long f) {
    return std::isnan(p(0, f)) && std::isnan(p(1, f)) && std::isnan(p(2, f));
}

std::string formatSeries(const std::vector<double>& values) {
    std::ostringstream out;
    out.precision(17);
    for (double v : values) out << ' ' << v;
    return out.str();
}

std::vector<double> parseSeries(const std::string& line) {
    std::istringstream in(line);
    std::vector<double> values;
    for (std::string v; in >> v;) values.push_back(std::stod(v));
    return values;
}

/// Runs `script` (python source) on `input` in `dir`; returns its stdout lines.
std::vector<std::string> runPython(const std::string& dir, const std::string& script,
                                   const std::string& input) {
    const std::string scriptPath = dir + "/reference.py", inPath = dir + "/input.txt",
                      outPath = dir + "/output.txt", errPath = dir + "/errors.txt";
    test::writeTextFile(scriptPath, script);
    test::writeTextFile(inPath, input);
    const std::string command = std::string(kPython) + " '" + scriptPath + "' '" + inPath +
                                "' > '" + outPath + "' 2> '" + errPath + "'";
    std::vector<std::string> lines;
    if (std::system(command.c_str()) != 0) {
        ADD_FAILURE() << command << " failed:\n" << test::readTextFile(errPath);
        return lines;
    }
    std::istringstream text(test::readTextFile(outPath));
    for (std::string line; std::getline(text, line);) lines.push_back(line);
    return lines;
}

// ---------------------------------------------------------------------------
// Butterworth design and frequency response

TEST(ButterworthDesign, SectionsMatchAnalyticPowerResponse) {
    const double rate = 100;
    double worst = 0;
    for (int order = 1; order <= 8; ++order)
        for (double cutoff : {0.5, 6.0, 20.0, 45.0}) {
            const std::vector<SecondOrderSection> sections =
                calcButterworthSections(cutoff, order, rate);
            EXPECT_EQ(sections.size(), static_cast<std::size_t>((order + 1) / 2));
            for (double f = 0; f < rate / 2; f += 0.25) {
                const std::complex<double> z1 = std::polar(1.0, -2 * kPi * f / rate);  // z^-1
                std::complex<double> h = 1;
                for (const SecondOrderSection& s : sections)
                    h *= (s.b0 + s.b1 * z1 + s.b2 * z1 * z1) / (1.0 + s.a1 * z1 + s.a2 * z1 * z1);
                const double error =
                    std::abs(std::norm(h) - calcAnalyticPower(f, cutoff, order, rate));
                worst = std::max(worst, error);
                ASSERT_LE(error, tol::kDesignResponse)
                    << "order " << order << ", cutoff " << cutoff << " Hz, at " << f << " Hz";
            }
        }
    std::cout << "[ measured ] design |H|^2 vs analytic: max error " << worst << "\n";
}

TEST(ButterworthLowpass, SteadyStateAmplitudeIsAnalyticPowerResponse) {
    const double rate = 100, cutoff = 6;
    const long frames = 4000;
    const std::vector<double> frequencies = {0.5, 2, 4, 5.5, 6, 6.5, 8, 12, 20, 35, 49};
    double worst = 0;
    for (int order : {1, 2, 3, 4, 6, 8}) {
        std::vector<Eigen::Matrix3Xd> sines;
        for (double f : frequencies) sines.push_back(makeSines(f, rate, frames));
        MarkerTrial trial = makeTrial(sines, rate);
        applyLowpass(trial, cutoff, order, rate);
        for (std::size_t i = 0; i < frequencies.size(); ++i) {
            const double expected = calcAnalyticPower(frequencies[i], cutoff, order, rate);
            for (int c = 0; c < 2; ++c) {
                const SineFit fit = fitSine(trial.positions[i], c, frequencies[i], rate, frames / 4,
                                            3 * frames / 4);
                const double error = std::abs(fit.amplitude - expected);
                worst = std::max(worst, error);
                EXPECT_LE(error, tol::kFilteredResponse)
                    << "order " << order << " at " << frequencies[i] << " Hz: gain "
                    << fit.amplitude << ", |H|^2 " << expected;
            }
            // A constant passes unchanged (unit gain at 0 Hz).
            EXPECT_NEAR(trial.positions[i](2, frames / 2), 0.25, tol::kFilteredResponse);
        }
    }
    std::cout << "[ measured ] filtered sine gain vs analytic |H|^2: max error " << worst << "\n";
}

TEST(ButterworthLowpass, CutoffIsSinglePassSoCombinedGainThereIsOneHalf) {
    const double rate = 200, cutoff = 10;
    MarkerTrial trial = makeTrial({makeSines(cutoff, rate, 4000)}, rate);
    applyLowpass(trial, cutoff, 4, rate);
    EXPECT_NEAR(fitSine(trial.positions[0], 0, cutoff, rate, 1000, 3000).amplitude, 0.5,
                tol::kFilteredResponse);
    // The documented -3 dB point of the combined filter.
    const double f3 =
        rate / kPi *
        std::atan(std::tan(kPi * cutoff / rate) * std::pow(std::sqrt(2.0) - 1, 1.0 / 8));
    MarkerTrial atF3 = makeTrial({makeSines(f3, rate, 4000)}, rate);
    applyLowpass(atF3, cutoff, 4, rate);
    EXPECT_NEAR(fitSine(atF3.positions[0], 0, f3, rate, 1000, 3000).amplitude, std::sqrt(0.5),
                tol::kFilteredResponse);
}

TEST(ButterworthLowpass, HasZeroPhase) {
    const double rate = 100;
    for (int order : {1, 2, 4, 7}) {
        for (double f : {1.0, 3.0, 5.0}) {
            MarkerTrial trial = makeTrial({makeSines(f, rate, 4000)}, rate);
            applyLowpass(trial, 6, order, rate);
            const SineFit fit = fitSine(trial.positions[0], 0, f, rate, 1000, 3000);
            EXPECT_LE(std::abs(fit.phase_rad), tol::kZeroPhase_rad)
                << "order " << order << " at " << f << " Hz";
        }
    }
    // A pulse keeps its peak frame, and the cross-correlation of input and
    // output peaks at lag 0.
    const long frames = 1000, centre = 437;
    Eigen::Matrix3Xd pulse = Eigen::Matrix3Xd::Zero(3, frames);
    for (long k = 0; k < frames; ++k) {
        const double u = static_cast<double>(k - centre) / 12.0;
        pulse.col(k) << std::exp(-u * u), 0.3 * std::exp(-u * u) * u, 0;
    }
    MarkerTrial trial = makeTrial({pulse}, rate);
    applyLowpass(trial, 4, 6, rate);
    Eigen::Index peak = 0;
    trial.positions[0].row(0).maxCoeff(&peak);
    EXPECT_EQ(peak, centre);
    for (int c = 0; c < 2; ++c) {
        long bestLag = 0;
        double best = -1;
        for (long lag = -30; lag <= 30; ++lag) {
            double sum = 0;
            for (long k = 100; k < frames - 100; ++k)
                sum += pulse(c, k) * trial.positions[0](c, k + lag);
            if (sum > best) {
                best = sum;
                bestLag = lag;
            }
        }
        EXPECT_EQ(bestLag, 0) << "coordinate " << c;
    }
}

// ---------------------------------------------------------------------------
// Runs, gaps and padding

TEST(ButterworthLowpass, GapLeavesNeighbouringRunsAsIfFilteredAlone) {
    const double rate = 100;
    const long frames = 1000, gapBegin = 400, gapEnd = 410;
    Eigen::Matrix3Xd p = makeNoisy(rate, frames, 7);
    setMissing(p, gapBegin, gapEnd);
    MarkerTrial whole = makeTrial({p}, rate);
    const LowpassReport report = applyLowpass(whole, 6, 4, rate);
    EXPECT_EQ(report.markers.at(0).runsFiltered, 2);
    EXPECT_EQ(report.markers.at(0).runsUnfiltered, 0);

    MarkerTrial before = makeTrial({p.leftCols(gapBegin)}, rate);
    MarkerTrial after = makeTrial({p.rightCols(frames - gapEnd)}, rate);
    applyLowpass(before, 6, 4, rate);
    applyLowpass(after, 6, 4, rate);
    for (long f = 0; f < frames; ++f)
        for (int c = 0; c < 3; ++c) {
            const double got = whole.positions[0](c, f);
            if (f < gapBegin)
                ASSERT_EQ(got, before.positions[0](c, f)) << "frame " << f;
            else if (f >= gapEnd)
                ASSERT_EQ(got, after.positions[0](c, f - gapEnd)) << "frame " << f;
            else
                ASSERT_TRUE(std::isnan(got)) << "frame " << f;
        }
}

TEST(ButterworthLowpass, ShortRunsGetLessPaddingOrStayUnfiltered) {
    const int order = 4;
    ASSERT_EQ(findLowpassPadFrames(order), 15);
    ASSERT_EQ(findMinLowpassRunFrames(order), 13);
    // Runs of 12 (too short), 13 and 15 (padding 12 and 14), 16 (full), one
    // missing frame between them.
    const std::vector<long> lengths = {12, 13, 15, 16};
    long frames = 0;
    for (long n : lengths) frames += n + 1;
    Eigen::Matrix3Xd p = makeNoisy(100, frames, 11);
    long f = 0;
    for (long n : lengths) {
        f += n;
        setMissing(p, f, f + 1);
        ++f;
    }
    // A sample with one NaN coordinate is missing too and stays as it was.
    p(1, frames - 1) = 0.5;
    MarkerTrial trial = makeTrial({p}, 100);
    const LowpassReport report = applyLowpass(trial, 6, order, 100);
    EXPECT_EQ(report.padFrames, 15);
    EXPECT_EQ(report.minRunFrames, 13);
    const MarkerLowpass& counts = report.markers.at(0);
    EXPECT_EQ(counts.label, "M1");
    EXPECT_EQ(counts.runsFiltered, 3);
    EXPECT_EQ(counts.runsReducedPadding, 2);
    EXPECT_EQ(counts.runsUnfiltered, 1);
    EXPECT_EQ(counts.framesUnfiltered, 12);
    EXPECT_EQ(report.calcTotal().runsFiltered, 3);
    for (long k = 0; k < 12; ++k)
        EXPECT_EQ(trial.positions[0].col(k), p.col(k)) << "unfiltered frame " << k;
    EXPECT_NE(trial.positions[0](0, 20), p(0, 20));
    EXPECT_EQ(trial.positions[0](1, frames - 1), 0.5);
    EXPECT_TRUE(std::isnan(trial.positions[0](0, frames - 1)));
}

TEST(ButterworthLowpass, MatchesScipySosfiltfiltAndFiltfilt) {
    if (!std::filesystem::exists(kPython)) GTEST_SKIP() << kPython << " not found";
    const std::string dir = test::makeTestDir();
    struct Case {
        int order;
        double cutoff_hz, rate_hz;
        long frames;
        unsigned seed;
    };
    // Full-padding runs of every order, and runs just long enough for reduced
    // padding (scipy is then given padlen = frames - 1, as we use).
    std::vector<Case> cases;
    for (int order = 1; order <= 8; ++order) cases.push_back({order, 6, 100, 500, 100u + order});
    cases.push_back({2, 20, 1000, 300, 201});
    cases.push_back({5, 40, 100, 200, 202});
    cases.push_back({4, 6, 100, 13, 203});
    cases.push_back({4, 6, 100, 15, 204});
    cases.push_back({3, 10, 120, 10, 205});
    cases.push_back({8, 6, 100, 26, 206});

    std::ostringstream input;
    std::vector<std::vector<double>> ours;
    for (const Case& c : cases) {
        MarkerTrial trial = makeTrial({makeNoisy(c.rate_hz, c.frames, c.seed)}, c.rate_hz);
        std::vector<double> raw;
        for (long k = 0; k < c.frames; ++k) raw.push_back(trial.positions[0](0, k));
        const LowpassReport report = applyLowpass(trial, c.cutoff_hz, c.order, c.rate_hz);
        ASSERT_EQ(report.markers[0].runsFiltered, 1);
        const long padlen = c.frames > report.padFrames ? -1 : c.frames - 1;
        input << c.order << ' ' << c.cutoff_hz << ' ' << c.rate_hz << ' ' << padlen
              << formatSeries(raw) << '\n';
        std::vector<double> filtered;
        for (long k = 0; k < c.frames; ++k) filtered.push_back(trial.positions[0](0, k));
        ours.push_back(filtered);
    }
    const std::vector<std::string> lines =
        runPython(dir,
                  "import sys\n"
                  "import numpy as np\n"
                  "from scipy import signal\n"
                  "for line in open(sys.argv[1]):\n"
                  "    w = line.split()\n"
                  "    order, fc, fs, padlen = int(w[0]), float(w[1]), float(w[2]), int(w[3])\n"
                  "    x = np.array(w[4:], dtype=float)\n"
                  "    kw = {} if padlen < 0 else {'padlen': padlen}\n"
                  "    sos = signal.butter(order, fc, fs=fs, output='sos')\n"
                  "    b, a = signal.butter(order, fc, fs=fs)\n"
                  "    for y in (signal.sosfiltfilt(sos, x, padtype='odd', **kw),\n"
                  "              signal.filtfilt(b, a, x, padtype='odd', **kw)):\n"
                  "        print(' '.join(repr(float(v)) for v in y))\n",
                  input.str());
    ASSERT_EQ(lines.size(), 2 * cases.size());
    double worstSos = 0, worstTf = 0;
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const std::vector<double> sos = parseSeries(lines[2 * i]),
                                  tf = parseSeries(lines[2 * i + 1]);
        ASSERT_EQ(sos.size(), ours[i].size());
        ASSERT_EQ(tf.size(), ours[i].size());
        for (std::size_t k = 0; k < sos.size(); ++k) {
            worstSos = std::max(worstSos, std::abs(ours[i][k] - sos[k]));
            ASSERT_NEAR(ours[i][k], sos[k], tol::kScipySos)
                << "case " << i << " (order " << cases[i].order << "), frame " << k;
            if (cases[i].order <= 4) {
                worstTf = std::max(worstTf, std::abs(ours[i][k] - tf[k]));
                ASSERT_NEAR(ours[i][k], tf[k], tol::kScipyTransferFunction)
                    << "case " << i << " (order " << cases[i].order << "), frame " << k;
            }
        }
    }
    std::cout << "[ measured ] vs scipy sosfiltfilt: max error " << worstSos
              << "; vs filtfilt(b, a), orders <= 4: " << worstTf << "\n";
}

TEST(ButterworthLowpass, IsDeterministic) {
    Eigen::Matrix3Xd p = makeNoisy(100, 700, 3);
    setMissing(p, 100, 103);
    MarkerTrial a = makeTrial({p, p}, 100), b = makeTrial({p, p}, 100);
    applyLowpass(a, 8, 5, 100);
    applyLowpass(b, 8, 5, 100);
    for (int m = 0; m < 2; ++m)
        for (long f = 0; f < p.cols(); ++f)
            for (int c = 0; c < 3; ++c) {
                const double x = a.positions[m](c, f), y = b.positions[m](c, f);
                ASSERT_TRUE(x == y || (std::isnan(x) && std::isnan(y)));
                ASSERT_TRUE(x == a.positions[0](c, f) || std::isnan(x));
            }
}

// ---------------------------------------------------------------------------
// Gap filling

TEST(GapFill, ReproducesSmoothSignalAndLeavesLongAndEndGaps) {
    const double rate = 100;
    const long frames = 1000;
    const Eigen::Matrix3Xd truth = makeSmooth(rate, frames);
    Eigen::Matrix3Xd p = truth;
    setMissing(p, 0, 3);       // leading gap
    setMissing(p, 200, 205);   // 5 frames
    setMissing(p, 500, 510);   // 10 frames
    setMissing(p, 700, 715);   // 15 frames: longer than the maximum
    setMissing(p, 996, 1000);  // trailing gap
    p(2, 502) = 0.5;           // a sample with two NaN coordinates is still missing
    MarkerTrial trial = makeTrial({p}, rate);
    const GapFillReport report = fillGaps(trial, 10);
    EXPECT_EQ(report.maxGapFrames, 10);
    const MarkerGapFill& counts = report.markers.at(0);
    EXPECT_EQ(counts.label, "M1");
    EXPECT_EQ(counts.gapsFilled, 2);
    EXPECT_EQ(counts.framesFilled, 15);
    EXPECT_EQ(counts.gapsLeft, 3);
    EXPECT_EQ(counts.framesLeft, 22);

    const Eigen::Matrix3Xd& got = trial.positions[0];
    double worst5 = 0, worst10 = 0;
    for (long f = 200; f < 205; ++f)
        worst5 = std::max(worst5, (got.col(f) - truth.col(f)).cwiseAbs().maxCoeff());
    for (long f = 500; f < 510; ++f)
        worst10 = std::max(worst10, (got.col(f) - truth.col(f)).cwiseAbs().maxCoeff());
    EXPECT_LE(worst5, tol::kFillGap5_m);
    EXPECT_LE(worst10, tol::kFillGap10_m);
    std::cout << "[ measured ] gap fill error: 5 frames " << worst5 * 1e3 << " mm, 10 frames "
              << worst10 * 1e3 << " mm\n";
    for (long f : {0L, 2L, 700L, 714L, 996L, 999L}) EXPECT_TRUE(isMissing(got, f)) << "frame " << f;
    // Valid samples are untouched.
    for (long f : {3L, 199L, 205L, 510L, 699L, 715L, 995L}) EXPECT_EQ(got.col(f), truth.col(f));
}

/// Knots of the gap that starts after valid frame `before`, by the documented
/// rule: up to kGapSplineKnotsPerSide valid frames each side, skipping gaps
/// of at most maxGap frames, stopping at longer gaps and at the ends.
std::vector<long> findKnots(const Eigen::Matrix3Xd& p, long before, long maxGap) {
    const auto isValid = [&](long f) { return !std::isnan(p.col(f).sum()); };
    std::vector<long> left, right;
    for (long f = before, run = 0; f >= 0 && static_cast<int>(left.size()) < kGapSplineKnotsPerSide;
         --f) {
        if (isValid(f)) {
            left.insert(left.begin(), f);
            run = 0;
        } else if (++run > maxGap || f == 0) {
            break;
        }
    }
    // A gap that reaches frame 0 is an end gap: knots before it are not used.
    long after = before + 1;
    while (!isValid(after)) ++after;
    for (long f = after, run = 0;
         f < p.cols() && static_cast<int>(right.size()) < kGapSplineKnotsPerSide; ++f) {
        if (isValid(f)) {
            right.push_back(f);
            run = 0;
        } else if (++run > maxGap) {
            break;
        }
    }
    left.insert(left.end(), right.begin(), right.end());
    return left;
}

TEST(GapFill, MatchesScipyNaturalCubicSpline) {
    if (!std::filesystem::exists(kPython)) GTEST_SKIP() << kPython << " not found";
    const std::string dir = test::makeTestDir();
    const double rate = 100;
    const long frames = 600, maxGap = 10;
    const Eigen::Matrix3Xd truth = makeSmooth(rate, frames);
    Eigen::Matrix3Xd p = truth;
    // Isolated gaps, two gaps close enough that each one's knots skip the
    // other, a gap next to one that stays missing, and one with few knots.
    setMissing(p, 100, 105);
    setMissing(p, 300, 303);
    setMissing(p, 305, 307);
    setMissing(p, 400, 450);  // stays missing
    setMissing(p, 452, 454);  // two knots on its left
    setMissing(p, 586, 596);  // near the end: four knots on its right
    MarkerTrial trial = makeTrial({p}, rate);
    fillGaps(trial, maxGap);
    const Eigen::Matrix3Xd& got = trial.positions[0];

    struct Gap {
        long before, after;  // valid frames either side
    };
    const std::vector<Gap> gaps = {{99, 105}, {299, 303}, {304, 307}, {451, 454}, {585, 596}};
    std::ostringstream input;
    for (const Gap& gap : gaps) {
        const std::vector<long> knots = findKnots(p, gap.before, maxGap);
        for (int c = 0; c < 3; ++c) {
            std::vector<double> x, y, t;
            for (long f : knots) {
                x.push_back(static_cast<double>(f));
                y.push_back(p(c, f));
            }
            for (long f = gap.before + 1; f < gap.after; ++f) t.push_back(static_cast<double>(f));
            input << x.size() << formatSeries(x) << formatSeries(y) << formatSeries(t) << '\n';
        }
    }
    // Second block: the spline through every valid sample of each segment
    // (frames 0..399 and 450..599), for the local-versus-global difference.
    for (const Gap& gap : gaps) {
        const long first = gap.before < 400 ? 0 : 450, last = gap.before < 400 ? 399 : frames - 1;
        for (int c = 0; c < 3; ++c) {
            std::vector<double> x, y, t;
            for (long f = first; f <= last; ++f)
                if (!std::isnan(p.col(f).sum())) {
                    x.push_back(static_cast<double>(f));
                    y.push_back(p(c, f));
                }
            for (long f = gap.before + 1; f < gap.after; ++f) t.push_back(static_cast<double>(f));
            input << x.size() << formatSeries(x) << formatSeries(y) << formatSeries(t) << '\n';
        }
    }
    const std::vector<std::string> lines =
        runPython(dir,
                  "import sys\n"
                  "import numpy as np\n"
                  "from scipy.interpolate import CubicSpline\n"
                  "for line in open(sys.argv[1]):\n"
                  "    w = line.split()\n"
                  "    n = int(w[0])\n"
                  "    v = np.array(w[1:], dtype=float)\n"
                  "    x, y, t = v[:n], v[n:2 * n], v[2 * n:]\n"
                  "    s = CubicSpline(x, y, bc_type='natural') if n > 2 else "
                  "(lambda u: np.interp(u, x, y))\n"
                  "    print(' '.join(repr(float(u)) for u in s(t)))\n",
                  input.str());
    ASSERT_EQ(lines.size(), 2 * 3 * gaps.size());
    double worstLocal = 0, worstGlobal = 0;
    for (std::size_t g = 0; g < gaps.size(); ++g)
        for (int c = 0; c < 3; ++c) {
            const std::vector<double> local = parseSeries(lines[3 * g + c]),
                                      global = parseSeries(lines[3 * (gaps.size() + g) + c]);
            ASSERT_EQ(local.size(), static_cast<std::size_t>(gaps[g].after - gaps[g].before - 1));
            for (std::size_t k = 0; k < local.size(); ++k) {
                const double value = got(c, gaps[g].before + 1 + static_cast<long>(k));
                worstLocal = std::max(worstLocal, std::abs(value - local[k]));
                worstGlobal = std::max(worstGlobal, std::abs(value - global[k]));
                EXPECT_NEAR(value, local[k], tol::kScipySpline_m)
                    << "gap " << g << ", coordinate " << c;
                EXPECT_NEAR(value, global[k], tol::kGlobalSpline_m)
                    << "gap " << g << ", coordinate " << c;
            }
        }
    std::cout << "[ measured ] gap fill vs scipy CubicSpline (same knots): " << worstLocal
              << " m; vs spline through the whole segment: " << worstGlobal << " m\n";
}

TEST(GapFill, DoesNotLookAcrossGapThatStaysMissing) {
    const double rate = 100;
    Eigen::Matrix3Xd p = makeSmooth(rate, 300);
    setMissing(p, 50, 100);   // stays missing
    setMissing(p, 101, 103);  // one knot on its left (frame 100), one on its right
    setMissing(p, 104, 200);  // stays missing
    MarkerTrial a = makeTrial({p}, rate);
    Eigen::Matrix3Xd changed = p;
    changed.leftCols(50).array() += 1.0;
    changed.rightCols(100).array() -= 2.0;
    MarkerTrial b = makeTrial({changed}, rate);
    const GapFillReport report = fillGaps(a, 5);
    fillGaps(b, 5);
    EXPECT_EQ(report.markers.at(0).gapsFilled, 1);
    EXPECT_EQ(report.markers.at(0).gapsLeft, 2);
    for (long f = 101; f < 103; ++f) {
        EXPECT_EQ(a.positions[0].col(f), b.positions[0].col(f));
        // Two knots: the straight line between them.
        const double u = static_cast<double>(f - 100) / 3;
        const Eigen::Vector3d line = (1 - u) * p.col(100) + u * p.col(103);
        EXPECT_LE((a.positions[0].col(f) - line).cwiseAbs().maxCoeff(), test::tol::kRoundoff);
    }
}

TEST(GapFill, PartlyMissingSamplesAndEdgeCases) {
    Eigen::Matrix3Xd p = makeSmooth(100, 50);
    p(1, 20) = kNaN;  // one coordinate missing: filled in all three
    p(0, 49) = kNaN;  // at the end: becomes NaN in all three
    Eigen::Matrix3Xd never = Eigen::Matrix3Xd::Constant(3, 50, kNaN);
    MarkerTrial trial = makeTrial({p, never}, 100);
    const GapFillReport report = fillGaps(trial, 3);
    EXPECT_TRUE(std::isfinite(trial.positions[0].col(20).sum()));
    EXPECT_LE((trial.positions[0].col(20) - makeSmooth(100, 50).col(20)).cwiseAbs().maxCoeff(),
              tol::kFillGap5_m);
    EXPECT_TRUE(isMissing(trial.positions[0], 49));
    EXPECT_EQ(report.markers.at(0).gapsFilled, 1);
    EXPECT_EQ(report.markers.at(0).gapsLeft, 1);
    EXPECT_EQ(report.markers.at(1).gapsFilled, 0);
    EXPECT_EQ(report.markers.at(1).gapsLeft, 1);
    EXPECT_EQ(report.markers.at(1).framesLeft, 50);
    const MarkerGapFill total = report.calcTotal();
    EXPECT_EQ(total.label, "all");
    EXPECT_EQ(total.framesFilled, 1);
    EXPECT_EQ(total.framesLeft, 51);

    // maxGapFrames = 0 fills nothing; an empty trial is fine.
    MarkerTrial none = makeTrial({makeSmooth(100, 50)}, 100);
    setMissing(none.positions[0], 10, 11);
    EXPECT_EQ(fillGaps(none, 0).markers.at(0).gapsLeft, 1);
    EXPECT_TRUE(isMissing(none.positions[0], 10));
    MarkerTrial empty;
    EXPECT_TRUE(fillGaps(empty, 5).markers.empty());
    EXPECT_TRUE(applyLowpass(empty, 6, 4, 100).markers.empty());
}

// ---------------------------------------------------------------------------
// Argument errors

TEST(SignalErrors, BadLowpassArgumentsThrowAndLeaveTrialUnchanged) {
    const Eigen::Matrix3Xd p = makeNoisy(100, 200, 5);
    struct Bad {
        double cutoff_hz;
        int order;
        double rate_hz;
        std::string item, text;
    };
    const std::vector<Bad> cases = {
        {0, 4, 100, "cutoff_hz", "strictly between 0 and half the sample rate (50 Hz), got 0"},
        {-1, 4, 100, "cutoff_hz", "got -1"},
        {50, 4, 100, "cutoff_hz", "got 50"},
        {70, 4, 100, "cutoff_hz", "got 70"},
        {kNaN, 4, 100, "cutoff_hz", "got nan"},
        {6, 0, 100, "order", "filter order must be 1 to 8, got 0"},
        {6, 9, 100, "order", "got 9"},
        {6, 4, 0, "rate_hz", "sample rate must be a positive number, got 0"},
        {6, 4, -100, "rate_hz", "got -100"},
        {6, 4, std::numeric_limits<double>::infinity(), "rate_hz", "got inf"},
    };
    for (const Bad& bad : cases) {
        MarkerTrial trial = makeTrial({p}, 100);
        try {
            applyLowpass(trial, bad.cutoff_hz, bad.order, bad.rate_hz);
            ADD_FAILURE() << "no error for " << bad.item << " " << bad.text;
        } catch (const Error& e) {
            EXPECT_EQ(e.where().item, bad.item);
            EXPECT_EQ(e.where().file, "synthetic.trc");
            EXPECT_NE(std::string(e.what()).find(bad.text), std::string::npos) << e.what();
        }
        EXPECT_EQ(trial.positions[0], p);
        EXPECT_THROW(calcButterworthSections(bad.cutoff_hz, bad.order, bad.rate_hz), Error);
    }
    // Every problem in one message.
    MarkerTrial trial = makeTrial({p}, 100);
    try {
        applyLowpass(trial, 0, 9, 100);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("2 problems"), std::string::npos) << message;
        EXPECT_NE(message.find("cutoff_hz"), std::string::npos) << message;
        EXPECT_NE(message.find("order"), std::string::npos) << message;
    }
}

TEST(SignalErrors, NegativeMaxGapThrows) {
    MarkerTrial trial = makeTrial({makeSmooth(100, 20)}, 100);
    try {
        fillGaps(trial, -1);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.where().item, "maxGapFrames");
        EXPECT_EQ(e.detail(), "the longest gap to fill must be 0 or more frames, got -1");
    }
}

}  // namespace
}  // namespace jointkin
