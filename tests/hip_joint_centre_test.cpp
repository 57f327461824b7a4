// HipJointCentre with one sacral marker: it stands for the PSIS midpoint in
// both published regressions (Bell 1990, Harrington 2007), and two PSIS that
// are one point (by name or through a Midpoint) are refused with a pointer to
// the sacrum option. Ground truth: a pelvis built in its ISB frame.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <string>

#include "jointkin/kinematics.h"
#include "jointkin/model_xml.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using SimTK::Transform;
using SimTK::Vec3;

std::string makeModel(const std::string& landmarks) {
    return R"(<?xml version="1.0"?>
<JointkinModel name="hjc">
  <Landmarks>
)" + landmarks +
           R"(
  </Landmarks>
  <Segment name="pelvis">
    <TrackedAnatomicalFrame origin="RASI">
      <PrimaryAxis axis="z" from="LASI" to="RASI"/>
      <SecondaryAxis axis="x" from="SACR" to="RASI"/>
    </TrackedAnatomicalFrame>
  </Segment>
  <Segment name="copy">
    <TrackedAnatomicalFrame origin="RASI">
      <PrimaryAxis axis="z" from="LASI" to="RASI"/>
      <SecondaryAxis axis="x" from="SACR" to="RASI"/>
    </TrackedAnatomicalFrame>
  </Segment>
  <Joint name="none" proximal="pelvis" distal="copy" side="none">
    <AngleSet name="zxy" sequence="ZXY">
      <Angle rotation="1" name="a" sign="1"/>
      <Angle rotation="2" name="b" sign="1"/>
      <Angle rotation="3" name="c" sign="1"/>
    </AngleSet>
  </Joint>
</JointkinModel>
)";
}

TEST(HipJointCentre, ASacralMarkerStandsForThePsisMidpointInBothRegressions) {
    const std::string hjc = R"(method="M" side="S" asis_right="RASI" asis_left="LASI")";
    std::string landmarks;
    for (const char* method : {"bell", "harrington"})
        for (const char* side : {"right", "left"}) {
            std::string attributes =
                test::replaceFirst(hjc, "\"M\"", std::string("\"") + method + "\"");
            attributes = test::replaceFirst(attributes, "\"S\"", std::string("\"") + side + "\"");
            const std::string name = std::string(method) + "_" + side;
            landmarks += "    <HipJointCentre name=\"" + name + "_sacrum\" " + attributes +
                         " sacrum=\"SACR\"/>\n";
            landmarks += "    <HipJointCentre name=\"" + name + "_psis\" " + attributes +
                         " psis_right=\"RPSI\" psis_left=\"LPSI\"/>\n";
        }
    const Model model = readModelText(makeModel(landmarks), "sacrum.xml");
    // The ISB pelvis (X anterior, Y cranial, Z right, origin at the ASIS
    // midpoint), PW = 0.26 m, PD = 0.16 m, the sacral marker at the PSIS midpoint.
    const double PW = 0.26, PD = 0.16;
    std::mt19937_64 rng(4);
    const Transform X_GcsPelvis(test::makeRandomRotation(rng), Vec3(0.2, 0.4, 0.95));
    MarkerTrial s;
    s.sourceFile = "static.synthetic";
    s.time_s = {0};
    auto add = [&](const char* name, const Vec3& p_Pelvis) {
        const Vec3 p = X_GcsPelvis * p_Pelvis;
        s.addMarker(name, Eigen::Matrix3Xd(Eigen::Vector3d(p[0], p[1], p[2])));
    };
    add("RASI", {0, 0, PW / 2});
    add("LASI", {0, 0, -PW / 2});
    add("RPSI", {-PD, 0.01, 0.045});
    add("LPSI", {-PD, -0.01, -0.045});
    add("SACR", {-PD, 0, 0});
    const Calibration c = calcCalibration(model, s);
    // Bell et al. 1990: (-0.19, -0.30, +-0.36) PW; Harrington et al. 2007 (mm):
    // (-0.24 PD - 9.9, -0.30 PW - 10.9, +-(0.33 PW + 7.3)).
    const std::map<std::string, Vec3> expected = {
        {"bell_right", {-0.19 * PW, -0.30 * PW, 0.36 * PW}},
        {"bell_left", {-0.19 * PW, -0.30 * PW, -0.36 * PW}},
        {"harrington_right", {-0.24 * PD - 0.0099, -0.30 * PW - 0.0109, 0.33 * PW + 0.0073}},
        {"harrington_left", {-0.24 * PD - 0.0099, -0.30 * PW - 0.0109, -(0.33 * PW + 0.0073)}}};
    for (const auto& [name, p_Pelvis] : expected)
        for (const char* variant : {"_sacrum", "_psis"}) {
            const int l = model.findLandmark(name + variant);
            ASSERT_GE(l, 0);
            const Vec3 got(c.landmarkValues_m[3 * l], c.landmarkValues_m[3 * l + 1],
                           c.landmarkValues_m[3 * l + 2]);
            EXPECT_LT((~X_GcsPelvis * got - p_Pelvis).norm(), 1e-12) << name << variant;
        }
}

TEST(HipJointCentre, OnePointForBothPsisIsRefusedWithThePointerToTheSacrum) {
    const std::string base =
        R"(    <HipJointCentre name="H" method="bell" side="right" asis_right="RASI" asis_left="LASI" )";
    // The same name twice.
    test::expectError(
        [&] {
            readModelText(makeModel(base + R"(psis_right="SACR" psis_left="SACR"/>)"), "a.xml");
        },
        {"a.xml:4", "psis_left", "uses one point, 'SACR', as psis_right and psis_left",
         "write sacrum=\"SACR\" in place of the two PSIS"});
    // A Midpoint of the sacral marker with itself is that marker: refused too.
    test::expectError(
        [&] {
            readModelText(makeModel(R"(    <Midpoint name="SACR2" points="SACR SACR"/>
)" + base + R"(psis_right="SACR" psis_left="SACR2"/>)"),
                          "b.xml");
        },
        {"b.xml:5", "uses one point, 'SACR' and 'SACR2' (SACR), as psis_right and psis_left",
         "write sacrum=\"SACR\""});
    // A sacrum and PSIS together, or one PSIS alone.
    test::expectError(
        [&] {
            readModelText(makeModel(base + R"(psis_right="RPSI" psis_left="LPSI" sacrum="SACR"/>)"),
                          "c.xml");
        },
        {"c.xml:4", "gives a sacrum and PSIS"});
    test::expectError([&] { readModelText(makeModel(base + R"(psis_right="RPSI"/>)"), "d.xml"); },
                      {"d.xml:4", "needs psis_right and psis_left, or sacrum"});
}

}  // namespace
}  // namespace jointkin
