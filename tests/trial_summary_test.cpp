// trial_summary.h: static spread, trial summary; MarkerTrial::findSampleRate.
#include "jointkin/trial_summary.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::LengthUnit;
using jointkin::MarkerTrial;
namespace test = jointkin::test;

using jointkin::test::kNaN;

// ---- static spread ------------------------------------------------------------

TEST(StaticSpread, KnownJitterAroundAFixedPoint) {
    // Four samples at +-a along x and +-b along y of p0 (so the mean is p0)
    // plus one missing frame: distances a, a, b, b.
    const double a = 0.002, b = 0.0005;
    const Eigen::Vector3d p0(0.25, 0.5, 1.0);
    Eigen::Matrix3Xd p(3, 5);
    p.col(0) = p0 + Eigen::Vector3d(a, 0, 0);
    p.col(1) = p0 - Eigen::Vector3d(a, 0, 0);
    p.col(2).setConstant(kNaN);
    p.col(3) = p0 + Eigen::Vector3d(0, b, 0);
    p.col(4) = p0 - Eigen::Vector3d(0, b, 0);
    Eigen::Matrix3Xd still = p0.replicate(1, 5);
    Eigen::Matrix3Xd gone = Eigen::Matrix3Xd::Constant(3, 5, kNaN);
    const std::vector<jointkin::MarkerSpread> spread =
        jointkin::calcStaticSpread(test::makeMarkerTrial({"J", "S", "G"}, {p, still, gone}));
    ASSERT_EQ(spread.size(), 3u);
    EXPECT_EQ(spread[0].label, "J");
    EXPECT_EQ(spread[0].validFrames, 4);
    EXPECT_NEAR(spread[0].rms_m, std::sqrt((2 * a * a + 2 * b * b) / 4), 1e-15);
    EXPECT_NEAR(spread[0].max_m, a, 1e-15);
    EXPECT_EQ(spread[1].validFrames, 5);
    EXPECT_EQ(spread[1].rms_m, 0);
    EXPECT_EQ(spread[1].max_m, 0);
    EXPECT_EQ(spread[2].validFrames, 0);
    EXPECT_TRUE(std::isnan(spread[2].rms_m));
    EXPECT_TRUE(std::isnan(spread[2].max_m));
}

TEST(StaticSpread, SeededGaussianJitterHasItsRms) {
    // 3-D Gaussian jitter of sigma per axis: the RMS distance from the mean
    // tends to sigma * sqrt(3); 20000 samples put it within 2 %.
    std::mt19937_64 rng(42);
    const double sigma_m = 0.0003;
    std::normal_distribution<double> noise(0, sigma_m);
    Eigen::Matrix3Xd p(3, 20000);
    for (Eigen::Index f = 0; f < p.cols(); ++f)
        p.col(f) =
            Eigen::Vector3d(0.3, -0.2, 0.9) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const jointkin::MarkerSpread s =
        jointkin::calcStaticSpread(test::makeMarkerTrial({"M"}, {p}))[0];
    EXPECT_NEAR(s.rms_m, sigma_m * std::sqrt(3.0), 0.02 * sigma_m * std::sqrt(3.0));
    EXPECT_GT(s.max_m, 3 * sigma_m);
    EXPECT_LT(s.max_m, 10 * sigma_m);
}

// ---- summary ------------------------------------------------------------------------

TEST(TrialSummary, RateIsTheMedianStepAndMissingIsCounted) {
    Eigen::Matrix3Xd a = Eigen::Matrix3Xd::Ones(3, 5), b = Eigen::Matrix3Xd::Ones(3, 5);
    a.col(1).setConstant(kNaN);
    a.col(3).setConstant(kNaN);
    MarkerTrial trial = test::makeMarkerTrial({"A", "B"}, {a, b}, "dir/walk.TRC");
    trial.time_s = {0.5, 0.51, 0.52, 0.55, 0.56};  // one gap of 3 steps
    trial.fileUnit = LengthUnit::Centimetre;
    const jointkin::TrialSummary s = jointkin::calcTrialSummary(trial);
    EXPECT_EQ(s.sourceFile, "dir/walk.TRC");
    EXPECT_EQ(jointkin::findTrialFormat(s.sourceFile)->name, "OpenSim TRC");
    EXPECT_EQ(s.labels, trial.labels);
    EXPECT_EQ(s.frameCount, 5);
    EXPECT_NEAR(s.rate_hz, 100, 1e-9);
    EXPECT_EQ(s.firstTime_s, 0.5);
    EXPECT_EQ(s.lastTime_s, 0.56);
    EXPECT_EQ(s.fileUnit, LengthUnit::Centimetre);
    EXPECT_EQ(s.unitSource, "file");
    EXPECT_EQ(s.missingSamples, (std::vector<long>{2, 0}));
}

TEST(TrialSummary, OneFrameHasNoRate) {
    const jointkin::TrialSummary s =
        jointkin::calcTrialSummary(test::readExampleTrial("examples/static_trial.mat"));
    EXPECT_EQ(jointkin::findTrialFormat(s.sourceFile)->name, "MATLAB .mat");
    EXPECT_EQ(s.frameCount, 1);
    EXPECT_TRUE(std::isnan(s.rate_hz));
    EXPECT_EQ(s.labels.size(), 12u);
}

TEST(SampleRate, IsTheSummaryRateFromTheMedianStep) {
    MarkerTrial trial = test::makeMarkerTrial({"A"}, {Eigen::Matrix3Xd::Ones(3, 6)});
    trial.time_s = {0, 0.01, 0.02, 0.05, 0.06, 0.08};  // steps 10, 10, 30, 10, 20 ms
    EXPECT_NEAR(trial.findSampleRate(), 100, 1e-9);
    trial.time_s = {0, 0.01, 0.03, 0.05};  // steps 10, 20, 20 ms: median 20 ms
    EXPECT_NEAR(trial.findSampleRate(), 50, 1e-9);
    trial.time_s = {0, 0.01, 0.02, 0.04};  // steps 10, 10, 20: median 10 ms
    EXPECT_NEAR(trial.findSampleRate(), 100, 1e-9);
    trial.time_s = {0, 0.02, 0.03, 0.04, 0.08};  // steps 20, 10, 10, 40: median (10 + 20) / 2
    EXPECT_NEAR(trial.findSampleRate(), 1 / 0.015, 1e-9);
    trial.time_s = {1, 1, 1};  // no positive step
    EXPECT_TRUE(std::isnan(trial.findSampleRate()));
    trial.time_s = {1};
    EXPECT_TRUE(std::isnan(trial.findSampleRate()));
}

// 1 / the median step by a full sort of a copy of the steps: the definition,
// without the counting table or the partial sort of findTimeStepRate().
double sortedMedianRate(const std::vector<double>& t) {
    std::vector<double> steps;
    for (size_t f = 0; f + 1 < t.size(); ++f) steps.push_back(t[f + 1] - t[f]);
    std::sort(steps.begin(), steps.end());
    const size_t half = steps.size() / 2;
    const double median = steps.size() % 2 ? steps[half] : (steps[half - 1] + steps[half]) / 2;
    return median > 0 ? 1 / median : std::numeric_limits<double>::quiet_NaN();
}

TEST(SampleRate, EqualsTheMedianOfTheSortedStepsToTheBit) {
    MarkerTrial trial;
    auto expectSorted = [&](const char* what) {
        SCOPED_TRACE(what);
        const double expected = sortedMedianRate(trial.time_s.toVector());
        const double got = trial.findTimeStepRate();
        EXPECT_TRUE(got == expected || (std::isnan(got) && std::isnan(expected)))
            << got << " vs " << expected;
    };
    // Times f / rate and f * (1 / rate), odd and even step counts: their steps
    // take 15-25 distinct values (the rounding of each time near it).
    for (const double rate : {60.0, 100.0, 120.0, 250.0, 1000.0})
        for (const size_t frames : {2u, 3u, 1000u, 1001u, 250000u, 250001u}) {
            std::vector<double> t(frames);
            for (size_t f = 0; f < frames; ++f) t[f] = static_cast<double>(f) / rate;
            trial.time_s = t;
            expectSorted("f / rate");
            for (size_t f = 0; f < frames; ++f) t[f] = static_cast<double>(f) * (1 / rate);
            trial.time_s = t;
            expectSorted("f * (1 / rate)");
        }
    // Dropped frames, and a median that falls between two step values.
    trial.time_s.clear();
    for (int f = 0; f < 5000; ++f)
        if (f % 7 != 3) trial.time_s.push_back(f / 250.0);
    expectSorted("every 7th frame dropped");
    trial.time_s = {0, 1, 2, 4, 6};
    expectSorted("steps 1 1 2 2: the median between them");
    // Jittered times: far more distinct steps than the table holds.
    std::mt19937 random(7);
    std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
    std::vector<double> jittered(20001);
    for (size_t f = 0; f < jittered.size(); ++f)
        jittered[f] = static_cast<double>(f) / 100 + jitter(random);
    trial.time_s = jittered;
    expectSorted("jittered");
    // Exactly the table's limit of distinct steps and one more, either side of it.
    for (const int distinct : {95, 96, 97, 200}) {
        trial.time_s = {0};
        for (int k = 0; k < 3 * distinct; ++k)
            trial.time_s.push_back(trial.time_s.back() + 0.01 + 1e-6 * (k % distinct));
        expectSorted("many distinct steps");
    }
}

}  // namespace
