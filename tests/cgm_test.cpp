// The CGM building blocks (cgm.h) on points made by construction, and on
// Vicon's own numbers where a block reproduces one of them.
#include "jointkin/cgm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "jointkin/frames.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using test::rotationsNear;

// Vicon stores its outputs as 32-bit floats (about 3e-5 mm at 500 mm, 4e-5 mm
// through its pelvis axes); the numbers below are rounded to 1e-5 mm.
constexpr double kFloatPoint_m = 1e-7;

SimTK::Vec3 mm(double x, double y, double z) {
    return SimTK::Vec3(x, y, z) / 1000;
}

TEST(CgmChord, RecoversAConstructedJointCentre) {
    std::mt19937_64 rng(15);
    std::uniform_real_distribution<double> u(0.03, 0.08);
    for (int trial = 0; trial < 200; ++trial) {
        const SimTK::Rotation R = test::makeRandomRotation(rng);
        const SimTK::Vec3 p_joint = R * SimTK::Vec3(u(rng), -u(rng), u(rng));
        const double offset = u(rng), height = 5 * u(rng);
        const SimTK::Vec3 p_lateral = p_joint + R * SimTK::Vec3(0, -offset, 0);
        const SimTK::Vec3 p_proximal = p_joint + R * SimTK::Vec3(0, 0, height);
        // The wand in the plane, on the other side of the line lateral-proximal.
        const SimTK::Vec3 p_wand = p_lateral + 0.6 * (p_proximal - p_lateral) +
                                   2 * (p_lateral - p_joint) + R * SimTK::Vec3(0, 0, u(rng));
        SimTK::Vec3 p_found;
        ASSERT_TRUE(calcChordPoint(p_wand, p_proximal, p_lateral, offset, p_found));
        EXPECT_LT((p_found - p_joint).norm(), 1e-12) << trial;
    }
}

TEST(CgmChord, ReproducesViconsKneeAndAnkleCentres) {
    // Frame 1 of FunctionalStatic.c3d (mm): Vicon's hip centre RFEP, knee
    // centre RFEO, ankle centre RTIO; knee width 99, ankle width 65, markers 14.
    const SimTK::Vec3 hip = mm(518.81726, 460.23141, 850.36456);
    const SimTK::Vec3 knee = mm(462.02225, 472.05554, 455.94333);
    const SimTK::Vec3 ankle = mm(413.29654, 440.37604, 61.36749);
    SimTK::Vec3 p;
    ASSERT_TRUE(calcChordPoint(mm(497.20624, 321.98535, 657.18512), hip,
                               mm(464.16785, 415.63174, 453.94287), (99.0 / 2 + 7) / 1000, p));
    EXPECT_LT((p - knee).norm(), 2 * kFloatPoint_m);
    ASSERT_TRUE(calcChordPoint(mm(427.39349, 322.45267, 306.90805), knee,
                               mm(409.10379, 401.26987, 65.02498), (65.0 / 2 + 7) / 1000, p));
    EXPECT_LT((p - ankle).norm(), 2 * kFloatPoint_m);
}

TEST(CgmChord, RefusesImpossibleGeometry) {
    const SimTK::Vec3 lateral(0, 0, 0), proximal(0, 0, 0.4), wand(0.1, 0, 0.2);
    SimTK::Vec3 p;
    EXPECT_FALSE(calcChordPoint(wand, proximal, lateral, 0.5, p));  // wider than the segment
    EXPECT_TRUE(std::isnan(p[0]));
    EXPECT_FALSE(calcChordPoint(SimTK::Vec3(0, 0, 0.2), proximal, lateral, 0.05, p));  // collinear
    EXPECT_FALSE(calcChordPoint(SimTK::Vec3(test::kNaN), proximal, lateral, 0.05, p));
}

TEST(CgmDavis, ReproducesViconsHipCentresInThePelvis) {
    // FunctionalStatic.c3d: leg lengths 880 and 885 mm, inter-ASIS 254.1367 mm,
    // ASIS-trochanter 64.784 (R) and 65.428 (L) mm, markers 14 mm. Vicon's
    // RFEP/LFEP in the pelvis frame built from its PEL* axes (mm).
    const double leg = (0.880 + 0.885) / 2, asis = 0.25413670349121094;
    const SimTK::Vec3 right =
        calcDavisHipCentreInPelvis(true, leg, asis, 0.06478399658203125, 0.014);
    const SimTK::Vec3 left =
        calcDavisHipCentreInPelvis(false, leg, asis, 0.0654280014038086, 0.014);
    EXPECT_LT((right - mm(-44.91263, -85.74785, -94.11004)).norm(), kFloatPoint_m);
    EXPECT_LT((left - mm(-45.52511, 85.74789, -94.30898)).norm(), kFloatPoint_m);
}

TEST(CgmDavis, AsisTrochanterDistanceFromLegLength) {
    // Plug-in Gait wrote 64.784 mm for a leg of 880 mm (0.1288 * 880 - 48.56).
    EXPECT_NEAR(calcAsisTrochanterDistance(0.880), 0.064784, 1e-12);
}

TEST(CgmFrames, PelvisFromConstructedMarkers) {
    std::mt19937_64 rng(7);
    for (int trial = 0; trial < 50; ++trial) {
        const SimTK::Transform X(test::makeRandomRotation(rng), SimTK::Vec3(0.3, -0.2, 0.9));
        // In the pelvis frame: ASIS at y = +-0.12, PSIS behind and a little up.
        const SimTK::Vec3 rasi = X * SimTK::Vec3(0, -0.12, 0), lasi = X * SimTK::Vec3(0, 0.12, 0);
        const SimTK::Vec3 rpsi = X * SimTK::Vec3(-0.17, -0.04, 0.03);
        const SimTK::Vec3 lpsi = X * SimTK::Vec3(-0.17, 0.04, 0.03);
        SimTK::Transform found;
        ASSERT_TRUE(calcCgmPelvisFrame(rasi, lasi, (rpsi + lpsi) / 2, found));
        // The PSIS lie above the ASIS plane's x axis: the constructed frame
        // is the one tilted by atan(0.03 / 0.17) about Y.
        const SimTK::Rotation tilt(std::atan2(0.03, 0.17), SimTK::YAxis);
        EXPECT_TRUE(rotationsNear(found.R(), X.R() * tilt, 1e-12));
        EXPECT_LT((found.p() - X.p()).norm(), 1e-15);
    }
}

TEST(CgmFrames, LimbAndFootAxesFromConstructedPoints) {
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 100; ++trial) {
        const SimTK::Rotation R = test::makeRandomRotation(rng);
        const SimTK::Vec3 knee(0.4, 0.5, 0.45), hip = knee + R * SimTK::Vec3(0, 0, 0.4);
        for (bool right : {true, false}) {
            // The lateral marker 56 mm to the side (right: -Y), 5 mm off the axis plane.
            const SimTK::Vec3 lateral = knee + R * SimTK::Vec3(0, right ? -0.056 : 0.056, 0.005);
            SimTK::Rotation found;
            ASSERT_TRUE(calcCgmLimbRotation(right, hip, knee, lateral, found));
            EXPECT_TRUE(rotationsNear(found, R, 1e-12));
        }
        SimTK::Rotation foot;
        ASSERT_TRUE(
            calcCgmFootRotation(R * SimTK::Vec3(0, 0, 0.15), R * SimTK::Vec3(0, 1, 0.3), foot));
        EXPECT_TRUE(rotationsNear(foot, R, 1e-12));
    }
}

}  // namespace
}  // namespace jointkin
