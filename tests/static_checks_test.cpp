// static_checks.h: length plausibility (unit mix-ups) of a static trial.
#include "jointkin/static_checks.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>
#include <limits>
#include <string>

#include "jointkin/error.h"
#include "jointkin/model_xml.h"
#include "support/test_support.h"

namespace {

using jointkin::test::expectError;

using jointkin::LengthUnit;
using jointkin::MarkerTrial;
namespace test = jointkin::test;

using jointkin::test::kNaN;

// ---- length plausibility --------------------------------------------------------

/// `trial` with every coordinate times `factor`, read as `unit` (from `unitSource`).
MarkerTrial makeScaled(const MarkerTrial& trial, double factor, LengthUnit unit,
                       const std::string& unitSource) {
    MarkerTrial scaled = trial;
    for (Eigen::Matrix3Xd& p : scaled.positions) p *= factor;
    scaled.fileUnit = unit;
    scaled.unitSource = unitSource;
    return scaled;
}

class LengthPlausibility : public ::testing::Test {
  protected:
    void SetUp() override {
        model_ = jointkin::readModelFile(test::sourcePath("models/knee_right.xml"));
        static_ = test::readExampleTrial("examples/static_trial.mat");
    }
    /// The static trial with every coordinate times `factor`, read as `unit`.
    MarkerTrial makeScaled(double factor, LengthUnit unit) const {
        return ::makeScaled(static_, factor, unit, "--units");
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

// ---- dynamic trials against the static one ---------------------------------------

class ClusterDistances : public ::testing::Test {
  protected:
    void SetUp() override {
        model_ = jointkin::readModelFile(test::sourcePath("models/knee_right.xml"));
        static_ = test::readExampleTrial("examples/static_trial.mat");
        dynamic_ = test::readExampleTrial("examples/jump_dynamic.mat");
    }
    /// The dynamic trial with every coordinate times `factor`, read as `unit`.
    MarkerTrial makeScaled(double factor, LengthUnit unit) const {
        return ::makeScaled(dynamic_, factor, unit, "file");
    }
    /// The dynamic trial with marker `moved` shifted by `shift_m` along the
    /// direction from `from` to it, in every frame.
    MarkerTrial makeStretched(const char* moved, const char* from, double shift_m) const {
        MarkerTrial stretched = dynamic_;
        Eigen::Matrix3Xd& p = stretched.positions[stretched.findMarker(moved)];
        const Eigen::Matrix3Xd& q = stretched.positions[stretched.findMarker(from)];
        for (Eigen::Index f = 0; f < p.cols(); ++f)
            p.col(f) += shift_m * (p.col(f) - q.col(f)).normalized();
        return stretched;
    }
    jointkin::Model model_;
    MarkerTrial static_, dynamic_;
};

TEST_F(ClusterDistances, TheBundledJumpMatchesItsStaticTrial) {
    ASSERT_EQ(dynamic_.frameCount(), 247);
    EXPECT_NO_THROW(jointkin::checkClusterDistances(model_, static_, dynamic_));
}

TEST_F(ClusterDistances, MillimetresReadAsMetresNameTrialMarkersDistancesAndUnit) {
    // T2-T1 of the document's static trial: 99.38 mm, by hand from its table.
    const MarkerTrial wrong = makeScaled(1000, LengthUnit::Metre);
    expectError(
        [&] { jointkin::checkClusterDistances(model_, static_, wrong); },
        {dynamic_.sourceFile + ": 2 problems", "segment 'thigh': T2 to T1 is 99.4 m",
         "(median of 64 sampled frames)", "0.0994 m in the static trial " + static_.sourceFile,
         "looks like mm read as m (the trial's unit was declared "
         "by the file)",
         "2 more distances of this segment differ too", "segment 'shank'"});
}

TEST_F(ClusterDistances, MetresReadAsMillimetresAndCentimetresAreNamedToo) {
    expectError(
        [&] {
            jointkin::checkClusterDistances(model_, static_,
                                            makeScaled(1e-3, LengthUnit::Millimetre));
        },
        {"T2 to T1 is 9.94e-05 m", "looks like m read as mm"});
    expectError(
        [&] {
            jointkin::checkClusterDistances(model_, static_,
                                            makeScaled(0.1, LengthUnit::Millimetre));
        },
        {"T2 to T1 is 0.00994 m", "looks like cm read as mm"});
}

TEST_F(ClusterDistances, AClusterOfAnotherShapeIsNotCalledAUnitError) {
    // T1 30 mm further from T2: a thigh cluster of another subject.
    expectError(
        [&] { jointkin::checkClusterDistances(model_, static_, makeStretched("T1", "T2", 0.030)); },
        {"segment 'thigh': T2 to T1 is 0.129 m", "0.0994 m in the static trial", "not a unit error",
         "another subject"});
}

TEST_F(ClusterDistances, SoftTissueStretchWithinToleranceIsAccepted) {
    // Tolerance of T2-T1: 5 mm + 10% of 99.4 mm = 14.9 mm.
    EXPECT_NO_THROW(
        jointkin::checkClusterDistances(model_, static_, makeStretched("T1", "T2", 0.014)));
    EXPECT_THROW(jointkin::checkClusterDistances(model_, static_, makeStretched("T1", "T2", 0.016)),
                 jointkin::Error);
}

TEST_F(ClusterDistances, BriefArtefactsAndMissingMarkersDoNotStopATrial) {
    MarkerTrial trial = dynamic_;
    // 20 frames with T1 50 mm off: the median over the samples ignores them.
    trial.positions[trial.findMarker("T1")].block(0, 100, 3, 20).array() += 0.05;
    // S3 never seen: calibration and the kernel flag it, this check skips it.
    trial.positions[trial.findMarker("S3")].setConstant(kNaN);
    EXPECT_NO_THROW(jointkin::checkClusterDistances(model_, static_, trial));
}

}  // namespace
