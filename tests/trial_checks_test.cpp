// trial_checks.h: static spread, length plausibility (unit mix-ups), trial
// summary, CSV export round trip, lab-axes rotation.
#include "jointkin/trial_checks.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::test::expectError;

using jointkin::Error;
using jointkin::LengthUnit;
using jointkin::MarkerTrial;
using jointkin::TrialReadOptions;
namespace test = jointkin::test;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A trial from columns of x, y, z (metres) per marker; times f / 100.
MarkerTrial makeTrial(const std::vector<std::string>& labels,
                      const std::vector<Eigen::Matrix3Xd>& positions_m,
                      const std::string& sourceFile = "hand.csv") {
    MarkerTrial trial;
    trial.sourceFile = sourceFile;
    trial.unitSource = "file";
    const long n = positions_m.empty() ? 0 : positions_m.front().cols();
    for (long f = 0; f < n; ++f) trial.time_s.push_back(static_cast<double>(f) / 100);
    for (size_t m = 0; m < labels.size(); ++m) trial.addMarker(labels[m], positions_m[m]);
    return trial;
}

MarkerTrial readExample(const std::string& relative) {
    return jointkin::readTrial(test::sourcePath(relative), TrialReadOptions{});
}

// Bit-for-bit equality of two trials' labels, times and coordinates (NaN
// equals NaN).
void expectSameTrial(const MarkerTrial& a, const MarkerTrial& b) {
    ASSERT_EQ(a.labels, b.labels);
    ASSERT_EQ(a.time_s, b.time_s);
    for (int m = 0; m < a.markerCount(); ++m) {
        ASSERT_EQ(a.positions[m].cols(), b.positions[m].cols());
        for (Eigen::Index f = 0; f < a.positions[m].cols(); ++f)
            for (Eigen::Index c = 0; c < 3; ++c) {
                const double x = a.positions[m](c, f), y = b.positions[m](c, f);
                if (std::isnan(x) && std::isnan(y)) continue;
                ASSERT_EQ(x, y) << a.labels[m] << " frame " << f << " coordinate " << c;
            }
    }
}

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
        jointkin::calcStaticSpread(makeTrial({"J", "S", "G"}, {p, still, gone}));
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
    const jointkin::MarkerSpread s = jointkin::calcStaticSpread(makeTrial({"M"}, {p}))[0];
    EXPECT_NEAR(s.rms_m, sigma_m * std::sqrt(3.0), 0.02 * sigma_m * std::sqrt(3.0));
    EXPECT_GT(s.max_m, 3 * sigma_m);
    EXPECT_LT(s.max_m, 10 * sigma_m);
}

// ---- length plausibility --------------------------------------------------------

class LengthPlausibility : public ::testing::Test {
  protected:
    void SetUp() override {
        model_ = jointkin::readModelFile(test::sourcePath("models/knee_right.xml"));
        static_ = readExample("examples/static_trial.mat");
    }
    /// The static trial with every coordinate times `factor`, read as `unit`.
    MarkerTrial makeScaled(double factor, LengthUnit unit) const {
        MarkerTrial scaled = static_;
        for (Eigen::Matrix3Xd& p : scaled.positions) p *= factor;
        scaled.fileUnit = unit;
        scaled.unitSource = "--units";
        return scaled;
    }
    /// The KJC-ASIS distance of `trial`, computed here from the markers, as
    /// the message prints it.
    std::string formatKneeToAsis(const MarkerTrial& trial) const {
        const auto at = [&](const char* name) -> Eigen::Vector3d {
            return trial.positions[trial.findMarker(name)].col(0);
        };
        const double d = ((at("LAT_KNEE") + at("MED_KNEE")) / 2 - at("ASIS")).norm();
        char text[32];
        std::snprintf(text, sizeof text, "%.3g m", d);
        return text;
    }
    jointkin::Model model_;
    MarkerTrial static_;
};

TEST_F(LengthPlausibility, DocumentStaticTrialInMillimetresPasses) {
    ASSERT_EQ(static_.fileUnit, LengthUnit::Millimetre);
    EXPECT_NO_THROW(jointkin::checkLengthPlausibility(model_, static_));
    // Several frames are averaged first.
    MarkerTrial three = static_;
    three.time_s = {0, 0.01, 0.02};
    for (Eigen::Matrix3Xd& p : three.positions) p = p.replicate(1, 3).eval();
    EXPECT_NO_THROW(jointkin::checkLengthPlausibility(model_, three));
}

TEST_F(LengthPlausibility, MillimetresReadAsMetresNameSegmentPointsAndUnit) {
    const MarkerTrial wrong = makeScaled(1000, LengthUnit::Metre);
    const std::string d = formatKneeToAsis(wrong);
    EXPECT_EQ(d, "535 m");  // from the document's coordinates, by hand
    expectError([&] { jointkin::checkLengthPlausibility(model_, wrong); },
                {static_.sourceFile, "2 problems", "segment 'thigh'", "segment 'shank'",
                 d + " between KJC and ASIS", "between AJC and KJC", "primary axis z",
                 "the file was read as m (given by --units); is it in mm?",
                 "3 more distances of this segment are implausible too"});
}

TEST_F(LengthPlausibility, MetresReadAsMillimetresNameTheOtherWay) {
    const MarkerTrial wrong = makeScaled(1e-3, LengthUnit::Millimetre);
    const std::string d = formatKneeToAsis(wrong);
    expectError([&] { jointkin::checkLengthPlausibility(model_, wrong); },
                {static_.sourceFile, "segment 'thigh'", d + " between KJC and ASIS",
                 "the file was read as mm (given by --units); is it in m?"});
}

TEST_F(LengthPlausibility, ClusterEdgesAreCheckedAndNanPointsSkipped) {
    MarkerTrial wrong = makeScaled(1000, LengthUnit::Metre);
    // Without ASIS the thigh's primary axis cannot be checked; its cluster can.
    wrong.positions[wrong.findMarker("ASIS")].setConstant(kNaN);
    const Eigen::Vector3d t1 = wrong.positions[wrong.findMarker("T1")].col(0);
    const Eigen::Vector3d t2 = wrong.positions[wrong.findMarker("T2")].col(0);
    char d[32];
    std::snprintf(d, sizeof d, "%.3g m between T2 and T1", (t1 - t2).norm());
    expectError(
        [&] { jointkin::checkLengthPlausibility(model_, wrong); },
        {"segment 'thigh'", d, "technical-frame cluster", "is it in mm?", "2 more distances"});
    // A NaN marker in a good trial is left to calibration.
    MarkerTrial good = static_;
    good.positions[good.findMarker("T1")].setConstant(kNaN);
    good.positions[good.findMarker("LAT_ANKLE")].setConstant(kNaN);
    EXPECT_NO_THROW(jointkin::checkLengthPlausibility(model_, good));
}

TEST_F(LengthPlausibility, CoincidentMarkersFitNoUnit) {
    MarkerTrial wrong = static_;
    wrong.positions[wrong.findMarker("S1")] = wrong.positions[wrong.findMarker("S3")];
    expectError([&] { jointkin::checkLengthPlausibility(model_, wrong); },
                {"segment 'shank'", "0 m between S1 and S3", "no unit (mm, cm, m)"});
}

// ---- summary ------------------------------------------------------------------------

TEST(TrialSummary, RateIsTheMedianStepAndMissingIsCounted) {
    Eigen::Matrix3Xd a = Eigen::Matrix3Xd::Ones(3, 5), b = Eigen::Matrix3Xd::Ones(3, 5);
    a.col(1).setConstant(kNaN);
    a.col(3).setConstant(kNaN);
    MarkerTrial trial = makeTrial({"A", "B"}, {a, b}, "dir/walk.TRC");
    trial.time_s = {0.5, 0.51, 0.52, 0.55, 0.56};  // one gap of 3 steps
    trial.fileUnit = LengthUnit::Centimetre;
    const jointkin::TrialSummary s = jointkin::calcTrialSummary(trial);
    EXPECT_EQ(s.sourceFile, "dir/walk.TRC");
    EXPECT_EQ(s.format, jointkin::TrialFormat::Trc);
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
        jointkin::calcTrialSummary(readExample("examples/static_trial.mat"));
    EXPECT_EQ(s.format, jointkin::TrialFormat::Mat);
    EXPECT_EQ(s.frameCount, 1);
    EXPECT_TRUE(std::isnan(s.rate_hz));
    EXPECT_EQ(s.labels.size(), 12u);
}

TEST(TrialFormat, ByExtensionInAnyCase) {
    using jointkin::TrialFormat;
    EXPECT_EQ(jointkin::findTrialFormat("a/b.C3D"), TrialFormat::C3d);
    EXPECT_EQ(jointkin::findTrialFormat("b.csv"), TrialFormat::Csv);
    EXPECT_EQ(jointkin::findTrialFormat("b.Mat"), TrialFormat::Mat);
    EXPECT_EQ(jointkin::findTrialFormat("b.txt"), TrialFormat::Unknown);
    EXPECT_FALSE(jointkin::canDeclareUnit(TrialFormat::Csv));
    EXPECT_TRUE(jointkin::canDeclareUnit(TrialFormat::C3d));
}

// ---- CSV export ------------------------------------------------------------------------

TEST(WriteTrialCsv, RoundTripsExactlyThroughReadCsvTrial) {
    MarkerTrial trial = readExample("examples/jump_dynamic.mat");
    const int t1 = trial.findMarker("T1");
    ASSERT_GE(t1, 0);
    trial.positions[t1].col(3).setConstant(kNaN);
    trial.positions[t1].middleCols(100, 7).setConstant(kNaN);
    trial.labels.back() += ", \"lateral\"";  // quoted in the header
    const std::string path = test::makeTestDir() + "/jump.csv";
    jointkin::writeTrialCsv(trial, path);
    TrialReadOptions mm;
    mm.unit = LengthUnit::Millimetre;
    const MarkerTrial back = jointkin::readCsvTrial(path, mm);
    expectSameTrial(trial, back);

    const std::string text = test::readTextFile(path);
    std::string header = "time";
    for (int m = 0; m + 1 < trial.markerCount(); ++m)
        for (const char* axis : {"_X", "_Y", "_Z"}) header += "," + trial.labels[m] + axis;
    header += ",\"T3, \"\"lateral\"\"_X\",\"T3, \"\"lateral\"\"_Y\",\"T3, \"\"lateral\"\"_Z\"";
    EXPECT_EQ(text.substr(0, text.find('\n')), header);
    // Frame 3: time with 17 digits, T1 (the 4th marker) as three empty fields.
    const size_t row = text.find("\n0.029999999999999999,");
    ASSERT_NE(row, std::string::npos);
    const std::string line = text.substr(row + 1, text.find('\n', row + 1) - row - 1);
    size_t fieldStart = 0;
    std::vector<std::string> fields;
    while (true) {
        const size_t comma = line.find(',', fieldStart);
        fields.push_back(line.substr(fieldStart, comma - fieldStart));
        if (comma == std::string::npos) break;
        fieldStart = comma + 1;
    }
    ASSERT_EQ(fields.size(), 19u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(fields[1 + 3 * t1 + c], "") << c;
    EXPECT_NE(fields[1], "");
}

TEST(WriteTrialCsv, RandomMillimetreValuesRoundTripExactly) {
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> coordinate_mm(-3000, 3000);
    Eigen::Matrix3Xd p(3, 500);
    for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = coordinate_mm(rng) * 1e-3;
    const MarkerTrial trial = makeTrial({"M"}, {p});
    const std::string path = test::makeTestDir() + "/random.csv";
    jointkin::writeTrialCsv(trial, path);
    TrialReadOptions mm;
    mm.unit = LengthUnit::Millimetre;
    expectSameTrial(trial, jointkin::readCsvTrial(path, mm));
}

TEST(WriteTrialCsv, AnyMetreValueComesBackWithinOneUlp) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> coordinate_m(-3, 3);
    Eigen::Matrix3Xd p(3, 2000);
    for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = coordinate_m(rng);
    const std::string path = test::makeTestDir() + "/metres.csv";
    jointkin::writeTrialCsv(makeTrial({"M"}, {p}), path);
    TrialReadOptions mm;
    mm.unit = LengthUnit::Millimetre;
    const Eigen::Matrix3Xd back = jointkin::readCsvTrial(path, mm).positions[0];
    for (Eigen::Index k = 0; k < p.size(); ++k)
        EXPECT_LE(std::abs(back(k) - p(k)), std::nextafter(std::abs(p(k)), 10.0) - std::abs(p(k)))
            << k;
}

TEST(WriteTrialCsv, UnwritablePathNamesIt) {
    const std::string path = test::makeTestDir() + "/no/such/folder/out.csv";
    expectError([&] { jointkin::writeTrialCsv(readExample("examples/static_trial.mat"), path); },
                {path, "cannot write"});
}

// ---- lab axes ------------------------------------------------------------------------

SimTK::Vec3 rotate(const SimTK::Rotation& R, const SimTK::Vec3& v) {
    return R * v;
}

TEST(LabAxes, PermutationsWithSignsAreExact) {
    const SimTK::Vec3 v(1.5, 2.25, -3.125);
    const std::optional<SimTK::Rotation> yUp = jointkin::parseLabAxes("x,-z,y");
    ASSERT_TRUE(yUp);
    EXPECT_EQ(rotate(*yUp, v), SimTK::Vec3(1.5, 3.125, 2.25));
    const std::optional<SimTK::Rotation> quarter = jointkin::parseLabAxes(" -Y , X ,+z ");
    ASSERT_TRUE(quarter);  // 90 degrees about z
    EXPECT_EQ(rotate(*quarter, v), SimTK::Vec3(-2.25, 1.5, -3.125));
    EXPECT_TRUE(test::rotationsNear(*quarter, SimTK::Rotation(SimTK::Pi / 2, SimTK::ZAxis),
                                    test::tol::kRoundoff));
    const std::optional<SimTK::Rotation> identity = jointkin::parseLabAxes("x,y,z");
    ASSERT_TRUE(identity);
    EXPECT_EQ(rotate(*identity, v), v);
}

TEST(LabAxes, Presets) {
    const std::optional<SimTK::Rotation> zUp = jointkin::parseLabAxes("Z-up");
    const std::optional<SimTK::Rotation> yUp = jointkin::parseLabAxes("y-up");
    ASSERT_TRUE(zUp);
    ASSERT_TRUE(yUp);
    EXPECT_EQ(zUp->asMat33(), SimTK::Rotation().asMat33());
    EXPECT_EQ(yUp->asMat33(), jointkin::parseLabAxes("x,-z,y")->asMat33());
    // An OpenSim lab: X forward, Y up, Z right. Up becomes +Z, forward stays
    // +X, right becomes -Y (so +Y is left: X forward, Y left, Z up).
    EXPECT_EQ(rotate(*yUp, SimTK::Vec3(0, 1, 0)), SimTK::Vec3(0, 0, 1));
    EXPECT_EQ(rotate(*yUp, SimTK::Vec3(1, 0, 0)), SimTK::Vec3(1, 0, 0));
    EXPECT_EQ(rotate(*yUp, SimTK::Vec3(0, 0, 1)), SimTK::Vec3(0, -1, 0));
}

TEST(LabAxes, MalformedOrLeftHandedSpecsAreRejected) {
    for (const char* spec : {"", "x,y", "x,y,z,x", "x,x,z", "x,-x,z", "x,y,-z", "y,x,z", "a,b,c",
                             "x,,y", "xy,z,y", "--x,y,z", "x;y;z", "x-up", "1,0,0"})
        EXPECT_FALSE(jointkin::parseLabAxes(spec)) << "'" << spec << "'";
}

TEST(LabAxes, ApplyRotatesEverySampleAndKeepsNan) {
    Eigen::Matrix3Xd p(3, 3);
    p << 1, 4, kNaN, 2, 5, kNaN, 3, 6, kNaN;
    MarkerTrial trial = makeTrial({"M"}, {p});
    jointkin::applyLabRotation(trial, *jointkin::parseLabAxes("x,-z,y"));
    EXPECT_EQ(trial.positions[0].col(0), Eigen::Vector3d(1, -3, 2));
    EXPECT_EQ(trial.positions[0].col(1), Eigen::Vector3d(4, -6, 5));
    EXPECT_TRUE(trial.positions[0].col(2).array().isNaN().all());

    // A general rotation and its inverse give back the samples to round-off.
    std::mt19937_64 rng(3);
    const SimTK::Rotation R = test::makeRandomRotation(rng);
    MarkerTrial turned = makeTrial({"M"}, {p});
    jointkin::applyLabRotation(turned, R);
    const SimTK::Vec3 expected = R * SimTK::Vec3(4, 5, 6);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(turned.positions[0](c, 1), expected[c], 1e-14);
    jointkin::applyLabRotation(turned, ~R);
    EXPECT_TRUE(turned.positions[0].leftCols(2).isApprox(p.leftCols(2), 1e-15));
    EXPECT_TRUE(turned.positions[0].col(2).array().isNaN().all());
}

TEST(LabAxes, YUpCopyRotatedBackEqualsTheOriginal) {
    const MarkerTrial original = readExample("examples/jump_dynamic.mat");
    const SimTK::Rotation R_ZupYup = *jointkin::parseLabAxes("y-up");
    MarkerTrial yUp = original;
    jointkin::applyLabRotation(yUp, ~R_ZupYup);  // what a Y-up lab would have recorded
    // Height is now the Y coordinate, the Z-up lab's -Y is its +Z.
    EXPECT_EQ(yUp.positions[2].row(1), original.positions[2].row(2));
    EXPECT_EQ(yUp.positions[2].row(2), -original.positions[2].row(1));
    jointkin::applyLabRotation(yUp, R_ZupYup);
    expectSameTrial(yUp, original);
}

}  // namespace
