// Segment frames: the document's three-marker rule on its own static thigh
// markers, degenerate clusters, and the two-axis anatomical construction.
#include "jointkin/frames.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "support/test_support.h"

namespace jointkin {
namespace {

using jointkin::test::kNaN;
const double kOneDegree = SimTK::Pi / 180;

// The document's static thigh markers, in metres.
const SimTK::Vec3 kT1(0.2639885, 0.5207175, 0.7081314);
const SimTK::Vec3 kT2(0.3286312, 0.4524911, 0.6758262);
const SimTK::Vec3 kT3(0.2926235, 0.4700835, 0.6222356);

TEST(ThreeMarkerFrame, MatchesHandComputedThighFrameOfTheDocument) {
    // Worked by hand from the document's MATLAB lines: T1 - T2 =
    // (-64.6427, 68.2264, 32.3052) mm, |T1 - T2| = 99.3839 mm, so
    // x = (-0.650435, 0.686494, 0.325055); then y = unit((T3 - T2) x x) and
    // z = unit(x x y). The 16-digit values come from an independent numpy
    // evaluation of the same lines and agree with the hand values above.
    const SimTK::Vec3 x(-0.6504347641929135, 0.6864939489800298, 0.32505488081724493);
    const SimTK::Vec3 y(0.6597593196491431, 0.7226735905287339, -0.20605951006543605);
    const SimTK::Vec3 z(-0.3763671846287995, 0.08042971817749967, -0.9229728071663212);
    SimTK::Transform X_GcsLcs;
    ASSERT_EQ(calcThreeMarkerFrame(kT2, kT1, kT3, kOneDegree, X_GcsLcs), FrameOk);
    const SimTK::Mat33& R = X_GcsLcs.R().asMat33();
    for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(R(r, 0), x[r], test::tol::kRoundoff);
        EXPECT_NEAR(R(r, 1), y[r], test::tol::kRoundoff);
        EXPECT_NEAR(R(r, 2), z[r], test::tol::kRoundoff);
        EXPECT_EQ(X_GcsLcs.p()[r], kT2[r]);  // origin is T2 exactly
    }
    EXPECT_NEAR(x[0], -0.650435, 1e-6);  // the hand value
}

TEST(ThreeMarkerFrame, IsRightHandedAndOrthonormalForRandomClusters) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    for (int trial = 0; trial < 1000; ++trial) {
        const SimTK::Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)),
            c(u(rng), u(rng), u(rng));
        SimTK::Transform X;
        if (calcThreeMarkerFrame(a, b, c, kOneDegree, X) != FrameOk) continue;
        const SimTK::Mat33& R = X.R().asMat33();
        const SimTK::Mat33 RtR = ~R * R;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                ASSERT_NEAR(RtR(i, j), i == j ? 1 : 0, test::tol::kRoundoff);
        ASSERT_NEAR(SimTK::det(R), 1, test::tol::kRoundoff);
        // y = unit(w x x) with w = plane - origin, so w is orthogonal to y and,
        // since z = x x y, w = (w.x) x + (w.z) z with w.z > 0.
        const SimTK::Vec3 toPlane_Lcs = ~X.R() * (c - a);
        ASSERT_NEAR(toPlane_Lcs[1], 0, 1e-12);
        ASSERT_GT(toPlane_Lcs[2], 0);
        const SimTK::Vec3 toAxis_Lcs = ~X.R() * (b - a);
        ASSERT_NEAR(toAxis_Lcs[1], 0, 1e-12);
        ASSERT_NEAR(toAxis_Lcs[2], 0, 1e-12);
        ASSERT_GT(toAxis_Lcs[0], 0);
    }
}

// Simbody's own construction from two directions is the reference: x along
// the axis marker exactly, z in the plane of the three markers, on the plane
// marker's side. The rule does four square roots and divides per frame, not
// Simbody's sequence of operations, so the two agree to rounding (a few ulp of
// elements no larger than 1), not to the bit.
TEST(ThreeMarkerFrame, AgreesWithSimbodysTwoAxisRotationToRounding) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> p(-2.0, 2.0);
    double worst = 0;
    int built = 0;
    for (int i = 0; i < 20000; ++i) {
        const SimTK::Vec3 o(p(rng), p(rng), p(rng)), a(p(rng), p(rng), p(rng)),
            c(p(rng), p(rng), p(rng));
        SimTK::Transform X;
        if (calcThreeMarkerFrame(o, a, c, kOneDegree, X) != FrameOk) continue;
        ++built;
        SimTK::Rotation expected;
        expected.setRotationFromTwoAxes(SimTK::UnitVec3(a - o), SimTK::XAxis, c - o, SimTK::ZAxis);
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k)
                worst = std::max(worst, std::abs(X.R()[r][k] - expected[r][k]));
        ASSERT_EQ(X.p(), o);
    }
    EXPECT_GT(built, 19000);
    EXPECT_LE(worst, 16 * std::numeric_limits<double>::epsilon()) << worst;
}

TEST(ThreeMarkerFrame, FlagsCollinearAndCoincidentClusters) {
    SimTK::Transform X;
    const SimTK::Vec3 o(0.1, 0.2, 0.3), e(0.1, 0, 0);
    EXPECT_EQ(calcThreeMarkerFrame(o, o + e, o + 2 * e, kOneDegree, X), FrameDegenerate);
    EXPECT_TRUE(std::isnan(X.p()[0]) && std::isnan(X.R()[1][2]));
    EXPECT_EQ(calcThreeMarkerFrame(o, o, o + SimTK::Vec3(0, 0.1, 0), kOneDegree, X),
              FrameDegenerate);
    // 0.5 degrees off the line is below a 1 degree limit; 2 degrees is above.
    const SimTK::Vec3 off05(std::cos(0.5 * kOneDegree), std::sin(0.5 * kOneDegree), 0);
    const SimTK::Vec3 off2(std::cos(2 * kOneDegree), std::sin(2 * kOneDegree), 0);
    EXPECT_EQ(calcThreeMarkerFrame(o, o + e, o + 0.1 * off05, kOneDegree, X), FrameDegenerate);
    EXPECT_EQ(calcThreeMarkerFrame(o, o + e, o + 0.1 * off2, kOneDegree, X), FrameOk);
    // Nearly opposite edges are as collinear as parallel ones.
    EXPECT_EQ(calcThreeMarkerFrame(o, o + e, o - 0.1 * off05, kOneDegree, X), FrameDegenerate);
}

TEST(ThreeMarkerFrame, FlagsMissingMarkers) {
    SimTK::Transform X;
    const SimTK::Vec3 nan(kNaN, kNaN, kNaN);
    EXPECT_EQ(calcThreeMarkerFrame(nan, kT1, kT3, kOneDegree, X), FrameMissingMarker);
    EXPECT_EQ(calcThreeMarkerFrame(kT2, SimTK::Vec3(0, kNaN, 0), kT3, kOneDegree, X),
              FrameMissingMarker);
    EXPECT_EQ(calcThreeMarkerFrame(kT2, kT1, nan, kOneDegree, X), FrameMissingMarker);
    EXPECT_TRUE(std::isnan(X.R()[0][0]));
}

TEST(TwoAxisFrame, PrimaryExactSecondaryInPlaneForEveryAxisPair) {
    std::mt19937_64 rng(17);
    std::normal_distribution<double> n;
    for (int p = 0; p < 3; ++p)
        for (int s = 0; s < 3; ++s) {
            if (p == s) continue;
            for (int trial = 0; trial < 200; ++trial) {
                const SimTK::Vec3 dp(n(rng), n(rng), n(rng)), ds(n(rng), n(rng), n(rng));
                SimTK::Rotation R;
                ASSERT_TRUE(calcRotationFromTwoAxes(Axis(p), dp, Axis(s), ds, kOneDegree, R) ||
                            std::abs(SimTK::dot(dp, ds)) > 0.999 * dp.norm() * ds.norm());
                if (std::isnan(R[0][0])) continue;
                const SimTK::Vec3 ep = R.col(p), es = R.col(s);
                ASSERT_NEAR((ep - dp / dp.norm()).norm(), 0, test::tol::kRoundoff);
                // Secondary: the part of ds orthogonal to ep, normalised.
                const SimTK::Vec3 expected =
                    (ds - SimTK::dot(ds, ep) * ep) / (ds - SimTK::dot(ds, ep) * ep).norm();
                ASSERT_NEAR((es - expected).norm(), 0, 1e-11);
                ASSERT_NEAR(SimTK::det(R.asMat33()), 1, test::tol::kRoundoff);
            }
        }
}

TEST(TwoAxisFrame, RejectsParallelOrZeroDirections) {
    SimTK::Rotation R;
    EXPECT_FALSE(calcRotationFromTwoAxes(Axis::Z, SimTK::Vec3(0, 0, 1), Axis::X,
                                         SimTK::Vec3(0, 0, 2), kOneDegree, R));
    EXPECT_TRUE(std::isnan(R[0][0]));
    EXPECT_FALSE(calcRotationFromTwoAxes(Axis::Z, SimTK::Vec3(0), Axis::X, SimTK::Vec3(1, 0, 0),
                                         kOneDegree, R));
    EXPECT_FALSE(calcRotationFromTwoAxes(Axis::Z, SimTK::Vec3(0, 0, 1), Axis::Z,
                                         SimTK::Vec3(1, 0, 0), kOneDegree, R));
}

}  // namespace
}  // namespace jointkin
