// trial_import.h: lab axes, marker maps and the import order.
#include "jointkin/trial_import.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/signal.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::Error;
using jointkin::MarkerTrial;
namespace test = jointkin::test;

using jointkin::test::kNaN;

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
    MarkerTrial trial = test::makeMarkerTrial({"M"}, {p});
    jointkin::applyLabRotation(trial, *jointkin::parseLabAxes("x,-z,y"));
    EXPECT_EQ(trial.positions[0].col(0), Eigen::Vector3d(1, -3, 2));
    EXPECT_EQ(trial.positions[0].col(1), Eigen::Vector3d(4, -6, 5));
    EXPECT_TRUE(trial.positions[0].col(2).array().isNaN().all());

    // A general rotation and its inverse give back the samples to round-off.
    std::mt19937_64 rng(3);
    const SimTK::Rotation R = test::makeRandomRotation(rng);
    MarkerTrial turned = test::makeMarkerTrial({"M"}, {p});
    jointkin::applyLabRotation(turned, R);
    const SimTK::Vec3 expected = R * SimTK::Vec3(4, 5, 6);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(turned.positions[0](c, 1), expected[c], 1e-14);
    jointkin::applyLabRotation(turned, ~R);
    EXPECT_TRUE(turned.positions[0].leftCols(2).isApprox(p.leftCols(2), 1e-15));
    EXPECT_TRUE(turned.positions[0].col(2).array().isNaN().all());
}

TEST(LabAxes, YUpCopyRotatedBackEqualsTheOriginal) {
    const MarkerTrial original = test::readExampleTrial("examples/jump_dynamic.mat");
    const SimTK::Rotation R_ZupYup = *jointkin::parseLabAxes("y-up");
    MarkerTrial yUp = original;
    jointkin::applyLabRotation(yUp, ~R_ZupYup);  // what a Y-up lab would have recorded
    // Height is now the Y coordinate, the Z-up lab's -Y is its +Z.
    EXPECT_EQ(yUp.positions[2].row(1), original.positions[2].row(2));
    EXPECT_EQ(yUp.positions[2].row(2), -original.positions[2].row(1));
    jointkin::applyLabRotation(yUp, R_ZupYup);
    test::expectSameTrial(yUp, original);
}

// ---- marker maps ---------------------------------------------------------------------

TEST(MarkerMaps, MergedMapRenamesAsTheTwoInTurn) {
    const jointkin::MarkerMap setup = {{"RX_T1", "T1"}, {"A", "B"}, {"Q", "T3"}};
    const jointkin::MarkerMap subject = {{"B", "C"}, {"A", "D"}, {"RX_S1", "S1"}};
    const std::vector<std::string> labels = {"RX_T1", "A", "Q", "RX_S1", "B2", "T2"};
    MarkerTrial inTurn = test::makeMarkerTrial(
        labels, std::vector<Eigen::Matrix3Xd>(labels.size(), Eigen::Matrix3Xd::Zero(3, 1)));
    MarkerTrial merged = inTurn;
    jointkin::applyMarkerMap(inTurn, setup);
    jointkin::applyMarkerMap(inTurn, subject);
    jointkin::applyMarkerMap(merged, jointkin::mergeMarkerMaps(setup, subject));
    EXPECT_EQ(merged.labels, inTurn.labels);
    // A -> B by the setup, B -> C by the subject; the subject's own A is not reached.
    EXPECT_EQ(merged.labels, (std::vector<std::string>{"T1", "C", "T3", "S1", "B2", "T2"}));
    EXPECT_TRUE(jointkin::mergeMarkerMaps({}, {}).empty());
    // A clash after the first map is a clash of the merged one.
    MarkerTrial clash = test::makeMarkerTrial(
        {"A", "B"}, {Eigen::Matrix3Xd::Zero(3, 1), Eigen::Matrix3Xd::Zero(3, 1)});
    EXPECT_THROW(
        jointkin::applyMarkerMap(clash, jointkin::mergeMarkerMaps({{"A", "B"}}, {{"B", "C"}})),
        Error);
}

// ---- the import order ---------------------------------------------------------------

TEST(ImportTrial, RunsTheStepsInTheDeclaredOrderAndRecordsThem) {
    // A 5-frame gap to fill and a signal to filter, in a lab with Y up.
    const int frames = 300;
    Eigen::Matrix3Xd p(3, frames);
    for (int f = 0; f < frames; ++f)
        p.col(f) = Eigen::Vector3d(0.1 * std::sin(f / 20.0), 0.9 + 0.01 * std::cos(f / 3.0), 0.2);
    p.middleCols(100, 5).setConstant(kNaN);
    const MarkerTrial read = test::makeMarkerTrial({"FILE_M"}, {p}, "walk.csv");
    jointkin::ImportSpec spec;
    spec.R_LabFile = *jointkin::parseLabAxes("y-up");
    spec.markerMap = {{"FILE_M", "M"}};
    spec.processing.gapFillMaxFrames = 10;
    spec.processing.lowpassCutoff_hz = 6;
    spec.processing.lowpassOrder = 2;
    std::vector<std::string> warnings;
    const jointkin::ImportedTrial imported =
        jointkin::importTrial(read, spec, [&](const std::string& w) { warnings.push_back(w); });

    // The same steps by hand, in the order trial_import.h declares.
    MarkerTrial expected = read;
    jointkin::applyLabRotation(expected, spec.R_LabFile);
    jointkin::applyMarkerMap(expected, spec.markerMap);
    const jointkin::MarkerGapFill filled = jointkin::fillGaps(expected, 10).calcTotal();
    jointkin::applyLowpass(expected, 6, 2, read.findSampleRate());
    test::expectSameTrial(imported.trial, expected);

    EXPECT_EQ(imported.steps,
              (std::vector<std::string>{"read", "lab_axes", "marker_map", "gap_fill", "lowpass"}));
    ASSERT_EQ(filled.framesFilled, 5);
    const std::vector<std::pair<std::string, double>> notes = {
        {"gap_fill_max_frames", 10},
        {"gap_fill_frames_filled", 5},
        {"gap_fill_frames_left", 0},
        {"lowpass_cutoff_hz", 6},
        {"lowpass_order", 2},
        {"lowpass_rate_hz", read.findSampleRate()},
        {"lowpass_frames_unfiltered", 0}};
    EXPECT_EQ(imported.processing, notes);
    EXPECT_NEAR(read.findSampleRate(), 100, 1e-9);
    EXPECT_TRUE(warnings.empty());
}

TEST(ImportTrial, WithoutProcessingOnlyRotatesAndRenames) {
    const MarkerTrial read = test::readExampleTrial("examples/jump_dynamic.mat");
    jointkin::ImportSpec spec;
    spec.markerMap = {{"T1", "THIGH1"}};
    const jointkin::ImportedTrial imported = jointkin::importTrial(read, spec, nullptr);
    EXPECT_EQ(imported.steps, (std::vector<std::string>{"read", "lab_axes", "marker_map"}));
    EXPECT_TRUE(imported.processing.empty());
    MarkerTrial expected = read;
    jointkin::applyLabRotation(expected, SimTK::Rotation());
    expected.labels[expected.findMarker("T1")] = "THIGH1";
    test::expectSameTrial(imported.trial, expected);
}

TEST(ImportTrial, FromAPathUsesTheSpecUnitForAFileThatDeclaresNone) {
    const MarkerTrial original = test::readExampleTrial("examples/jump_dynamic.mat");
    const std::string path = test::makeTestDir() + "/jump.csv";
    jointkin::writeTrialCsv(original, path);
    jointkin::ImportSpec spec;
    spec.unit = jointkin::LengthUnit::Millimetre;
    spec.unitSource = "setup s.xml";
    const jointkin::ImportedTrial imported = jointkin::importTrial(path, spec, nullptr);
    EXPECT_EQ(imported.trial.unitSource, "setup s.xml");
    test::expectSameTrial(imported.trial, original);
    test::expectError([&] { jointkin::importTrial(path, jointkin::ImportSpec{}, nullptr); },
                      {path, "declares no units"});
}

}  // namespace
