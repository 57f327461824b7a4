// static_checks.h: length plausibility (unit mix-ups) of a static trial.
#include "jointkin/static_checks.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>
#include <limits>
#include <string>

#include "jointkin/model_xml.h"
#include "support/test_support.h"

namespace {

using jointkin::test::expectError;

using jointkin::LengthUnit;
using jointkin::MarkerTrial;
namespace test = jointkin::test;

using jointkin::test::kNaN;

// ---- length plausibility --------------------------------------------------------

class LengthPlausibility : public ::testing::Test {
  protected:
    void SetUp() override {
        model_ = jointkin::readModelFile(test::sourcePath("models/knee_right.xml"));
        static_ = test::readExampleTrial("examples/static_trial.mat");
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

}  // namespace
