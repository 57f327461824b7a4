// Euler/Cardan angles against ground truth built from elementary rotations,
// against Simbody's conversion, and against the source document's formulas.
#include "jointkin/rotation_sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/test_support.h"

namespace jointkin {
namespace {

using test::tol::kExactAngle_rad;

// All 24: 12 axis orders, body- and space-fixed.
std::vector<RotationSequence> makeAllSequences() {
    std::vector<RotationSequence> all;
    for (const char* axes :
         {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"})
        for (const char* type : {"body-fixed", "space-fixed"})
            all.push_back(*RotationSequence::parse(axes, type));
    return all;
}

SimTK::CoordinateAxis toSimTK(Axis a) {
    return SimTK::CoordinateAxis(static_cast<int>(a));
}

// Ground truth by definition: the product of elementary rotations, written
// here independently of the library (body-fixed R1 R2 R3, space-fixed R3 R2 R1).
SimTK::Rotation composeElementary(const SimTK::Vec3& q, const RotationSequence& s) {
    const SimTK::Rotation R1(q[0], toSimTK(s.axes[0]));
    const SimTK::Rotation R2(q[1], toSimTK(s.axes[1]));
    const SimTK::Rotation R3(q[2], toSimTK(s.axes[2]));
    return s.type == RotationType::BodyFixed ? R1 * R2 * R3 : R3 * R2 * R1;
}

// Random angles inside the principal ranges (away from the range ends).
SimTK::Vec3 makeRandomAngles(std::mt19937_64& rng, const RotationSequence& s) {
    std::uniform_real_distribution<double> outer(-0.999 * SimTK::Pi, 0.999 * SimTK::Pi);
    std::uniform_real_distribution<double> cardan(-0.49 * SimTK::Pi, 0.49 * SimTK::Pi);
    std::uniform_real_distribution<double> euler(0.01 * SimTK::Pi, 0.99 * SimTK::Pi);
    return {outer(rng), s.isEuler() ? euler(rng) : cardan(rng), outer(rng)};
}

TEST(RotationSequence, RecoversGeneratingAnglesOfEverySequence) {
    std::mt19937_64 rng(20261213);
    for (const RotationSequence& s : makeAllSequences()) {
        for (int trial = 0; trial < 2000; ++trial) {
            const SimTK::Vec3 q = makeRandomAngles(rng, s);
            const SimTK::Vec3 got = calcSequenceAngles(composeElementary(q, s), s);
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(got[k], q[k], kExactAngle_rad)
                    << s.typeName() << " " << s.axesName() << " angle " << k << " of " << q;
        }
    }
}

TEST(RotationSequence, AgreesWithSimbodyConversionOnRandomRotations) {
    std::mt19937_64 rng(7);
    for (const RotationSequence& s : makeAllSequences()) {
        for (int trial = 0; trial < 2000; ++trial) {
            const SimTK::Rotation R = test::makeRandomRotation(rng);
            const SimTK::Vec3 ours = calcSequenceAngles(R, s);
            const SimTK::Vec3 simbody = R.convertThreeAxesRotationToThreeAngles(
                s.type == RotationType::BodyFixed ? SimTK::BodyRotationSequence
                                                  : SimTK::SpaceRotationSequence,
                toSimTK(s.axes[0]), toSimTK(s.axes[1]), toSimTK(s.axes[2]));
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(ours[k], simbody[k], kExactAngle_rad)
                    << s.typeName() << " " << s.axesName() << " angle " << k;
        }
    }
}

TEST(RotationSequence, RandomRotationsRoundTripThroughTheirAngles) {
    std::mt19937_64 rng(99);
    for (const RotationSequence& s : makeAllSequences())
        for (int trial = 0; trial < 1000; ++trial) {
            const SimTK::Rotation R = test::makeRandomRotation(rng);
            ASSERT_TRUE(test::rotationsNear(composeElementary(calcSequenceAngles(R, s), s), R,
                                            kExactAngle_rad))
                << s.typeName() << " " << s.axesName();
        }
}

// The source document's formulas, transcribed literally (r_ij 1-based).
SimTK::Vec3 calcDocumentZyx(const SimTK::Mat33& r) {
    const double phi = std::atan2(r(2, 1), r(2, 2));
    const double theta = std::atan2(-r(2, 0), std::sqrt(r(0, 0) * r(0, 0) + r(1, 0) * r(1, 0)));
    const double psi = std::atan2(r(1, 0), r(0, 0));
    return {psi, theta, phi};  // in sequence order Z, Y, X
}

SimTK::Vec3 calcDocumentXyz(const SimTK::Mat33& r) {
    const double beta = std::atan2(r(0, 2), std::sqrt(r(0, 0) * r(0, 0) + r(0, 1) * r(0, 1)));
    const double cb = std::cos(beta);
    const double alpha = std::atan2(-r(1, 2) / cb, r(2, 2) / cb);
    const double gamma = std::atan2(-r(0, 1) / cb, r(0, 0) / cb);
    return {alpha, beta, gamma};
}

TEST(RotationSequence, MatchesTheDocumentFormulasForZyxAndXyz) {
    std::mt19937_64 rng(3);
    const RotationSequence zyx = *RotationSequence::parse("ZYX", "body-fixed");
    const RotationSequence xyz = *RotationSequence::parse("XYZ", "body-fixed");
    double worst = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        const SimTK::Rotation R = test::makeRandomRotation(rng);
        const SimTK::Vec3 a = calcSequenceAngles(R, zyx) - calcDocumentZyx(R);
        const SimTK::Vec3 b = calcSequenceAngles(R, xyz) - calcDocumentXyz(R);
        for (int k = 0; k < 3; ++k) worst = std::max({worst, std::abs(a[k]), std::abs(b[k])});
    }
    // Away from gimbal lock the two only differ by rounding.
    EXPECT_LT(worst, 1e-11);
}

TEST(RotationSequence, StaysExactNearAndAtGimbalLock) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> outer(-3.0, 3.0);
    for (const RotationSequence& s : makeAllSequences()) {
        const std::vector<double> lockValues =
            s.isEuler() ? std::vector<double>{0.0, SimTK::Pi}
                        : std::vector<double>{-SimTK::Pi / 2, SimTK::Pi / 2};
        for (double lock : lockValues)
            for (double delta : {1e-6, 1e-7, 1e-9, 1e-12, 0.0}) {
                const double toward = lock > 0 ? -1 : 1;  // stay inside the principal range
                const SimTK::Vec3 q(outer(rng), lock + toward * delta, outer(rng));
                const SimTK::Rotation R = composeElementary(q, s);
                const SimTK::Vec3 got = calcSequenceAngles(R, s);
                ASSERT_TRUE(test::rotationsNear(composeElementary(got, s), R, kExactAngle_rad))
                    << s.typeName() << " " << s.axesName() << " delta " << delta;
                EXPECT_NEAR(got[1], q[1], 1e-8) << s.axesName() << " delta " << delta;
                EXPECT_TRUE(isNearGimbalLock(got[1], s, 1e-5)) << s.axesName();
            }
    }
}

TEST(RotationSequence, GimbalFlagOnlyInsideTheMargin) {
    const RotationSequence xyz = *RotationSequence::parse("XYZ", "body-fixed");
    const RotationSequence zxz = *RotationSequence::parse("ZXZ", "body-fixed");
    const double margin = SimTK::Pi / 180;
    EXPECT_TRUE(isNearGimbalLock(SimTK::Pi / 2 - 0.9 * margin, xyz, margin));
    EXPECT_FALSE(isNearGimbalLock(SimTK::Pi / 2 - 1.1 * margin, xyz, margin));
    EXPECT_TRUE(isNearGimbalLock(0.9 * margin, zxz, margin));
    EXPECT_FALSE(isNearGimbalLock(1.1 * margin, zxz, margin));
    EXPECT_TRUE(isNearGimbalLock(SimTK::Pi - 0.9 * margin, zxz, margin));
}

TEST(RotationSequence, ParsesTheTwelveSequencesAndRejectsOthers) {
    EXPECT_EQ(makeAllSequences().size(), 24u);
    const std::optional<RotationSequence> s = RotationSequence::parse("zyx", "space-fixed");
    ASSERT_TRUE(s);
    EXPECT_EQ(s->axesName(), "ZYX");
    EXPECT_EQ(s->type, RotationType::SpaceFixed);
    for (const char* bad : {"XXY", "XYY", "XY", "XYZX", "ABC", ""})
        EXPECT_FALSE(RotationSequence::parse(bad, "body-fixed")) << bad;
    EXPECT_FALSE(RotationSequence::parse("XYZ", "bodyfixed"));
}

}  // namespace
}  // namespace jointkin
