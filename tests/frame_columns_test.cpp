// The column form of the kernel (kinematics/frame_columns.h) against the
// per-frame expressions it stands for (Simbody's, and the three-marker rule
// of frames.cpp), frame by frame and to the bit, on random markers and
// rotations: near-degenerate and collinear clusters, NaN markers, rotations
// at and near gimbal lock of every sequence, and the angles of rotations
// built from known angles.
#include "kinematics/frame_columns.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "jointkin/frames.h"
#include "jointkin/rotation_sequence.h"
#include "support/bulk_math.h"
#include "support/numbers.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using test::kNaN;
const double kDeg = SimTK::Pi / 180;

// Same bits (so NaN equals NaN only when the two NaNs are the same NaN).
::testing::AssertionResult isSameBits(double a, double b) {
    if (std::memcmp(&a, &b, sizeof a) == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << a << " and " << b << " differ in their bits";
}

void expectSamePose(const PoseColumns& columns, long f, const SimTK::Transform& X) {
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            EXPECT_TRUE(isSameBits(columns.R(i, j)[f], X.R().asMat33()(i, j)))
                << "frame " << f << " R(" << i << "," << j << ")";
        EXPECT_TRUE(isSameBits(columns.p(i)[f], X.p()[i])) << "frame " << f << " p " << i;
    }
}

SimTK::Vec3 makeRandomPoint(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> p(-2.0, 2.0);
    return {p(rng), p(rng), p(rng)};
}

// Origin, axis and plane markers of n frames: most random, some collinear or
// nearly so, some coincident, some with a NaN coordinate.
std::vector<std::array<SimTK::Vec3, 3>> makeTriads(long n, std::mt19937_64& rng) {
    std::vector<std::array<SimTK::Vec3, 3>> triads(static_cast<size_t>(n));
    std::uniform_int_distribution<int> kind(0, 9);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (auto& t : triads) {
        for (SimTK::Vec3& p : t) p = makeRandomPoint(rng);
        switch (kind(rng)) {
            case 0:  // collinear
                t[2] = t[0] + 0.7 * (t[1] - t[0]);
                break;
            case 1: {  // within about the 1 degree margin of collinear
                const SimTK::Vec3 side = SimTK::cross(t[1] - t[0], makeRandomPoint(rng));
                t[2] = t[0] + (t[1] - t[0]) +
                       0.0175 * (0.9 + 0.2 * unit(rng)) * (t[1] - t[0]).norm() * side / side.norm();
                break;
            }
            case 2:  // coincident origin and axis
                t[1] = t[0];
                break;
            case 3:  // a missing coordinate
                t[static_cast<size_t>(kind(rng) % 3)][kind(rng) % 3] = kNaN;
                break;
            default:
                break;
        }
    }
    return triads;
}

// X and flags of the triads against calcThreeMarkerFrameSine(), frame by frame
// and to the bit; the sample must hold every case.
void expectTheScalarRule(const std::vector<std::array<SimTK::Vec3, 3>>& triads, double sinMinAngle,
                         const PoseColumns& X, const std::vector<unsigned char>& flags) {
    int flagged[3] = {0, 0, 0};
    const long n = static_cast<long>(triads.size());
    for (long f = 0; f < n; ++f) {
        SimTK::Transform expected;
        const FrameFlag flag = calcThreeMarkerFrameSine(triads[f][0], triads[f][1], triads[f][2],
                                                        sinMinAngle, expected);
        EXPECT_EQ(flags[f], flag) << "frame " << f;
        ++flagged[flag];
        expectSamePose(X, f, expected);
    }
    EXPECT_GT(flagged[FrameOk], n / 2);
    EXPECT_GT(flagged[FrameMissingMarker], 0);
    EXPECT_GT(flagged[FrameDegenerate], 0);
}

// The library's pi is Simbody's to the bit: the library takes it from the
// compile instead of from libSimTKcommon.so (support/numbers.h), and every
// angle it gives must stay what it was.
TEST(Numbers, PiIsSimbodysPiToTheBit) {
    EXPECT_EQ(std::memcmp(&jointkin::kPi, &SimTK::Pi, sizeof(double)), 0);
    EXPECT_EQ(static_cast<double>(SimTK_PI), SimTK::Pi);
}

TEST(FrameColumns, ThreeMarkerPosesEqualTheScalarRuleToTheBit) {
    std::mt19937_64 rng(11);
    const long n = 1001;  // not a multiple of any vector width
    const auto triads = makeTriads(n, rng);
    TriadColumns triad;
    triad.resize(n);
    for (long f = 0; f < n; ++f)
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c) triad.column(k, c)[f] = triads[f][k][c];
    const double sinMinAngle = std::sin(1 * kDeg);
    PoseColumns X;
    std::vector<unsigned char> flags(n);
    calcThreeMarkerPoseColumns(triad, sinMinAngle, X, flags.data());
    expectTheScalarRule(triads, sinMinAngle, X, flags);
}

TEST(FrameColumns, ThreeMarkerPosesFromRowsEqualTheScalarRuleToTheBit) {
    std::mt19937_64 rng(12);
    const long n = 1003;  // three frames after the last group of four
    const auto triads = makeTriads(n, rng);
    std::vector<double> rows[3];
    for (int k = 0; k < 3; ++k)
        for (long f = 0; f < n; ++f)
            for (int c = 0; c < 3; ++c) rows[k].push_back(triads[f][k][c]);
    const double* pointers[3] = {rows[0].data(), rows[1].data(), rows[2].data()};
    const double sinMinAngle = std::sin(1 * kDeg);
    TriadColumns scratch;
    PoseColumns X;
    std::vector<unsigned char> flags(n);
    calcThreeMarkerPoseRows(pointers, n, sinMinAngle, scratch, X, flags.data());
    expectTheScalarRule(triads, sinMinAngle, X, flags);
}

PoseColumns makePoseColumns(long n, std::mt19937_64& rng, std::vector<SimTK::Transform>& X) {
    X.resize(static_cast<size_t>(n));
    for (long f = 0; f < n; ++f)
        X[f] = f % 10 == 3 ? makeNaNTransform()
                           : SimTK::Transform(test::makeRandomRotation(rng), makeRandomPoint(rng));
    PoseColumns columns;
    columns.resize(n);
    loadPoseColumns(X.data(), columns);
    return columns;
}

TEST(FrameColumns, ComposedPosesPointsAndRelativeRotationsEqualSimbody) {
    std::mt19937_64 rng(12);
    const long n = 333;
    std::vector<SimTK::Transform> prox, dist;
    const PoseColumns proxColumns = makePoseColumns(n, rng, prox);
    const PoseColumns distColumns = makePoseColumns(n, rng, dist);
    const SimTK::Transform X_LcsAcs(test::makeRandomRotation(rng), makeRandomPoint(rng));
    const SimTK::Vec3 p_LcsL = makeRandomPoint(rng);

    const SimTK::Rotation R_LcsAcsDist = test::makeRandomRotation(rng);

    PoseColumns composed, relative, fromTechnical;
    composePoseColumns(proxColumns, X_LcsAcs, composed);
    std::vector<double> points(3 * n);
    calcPointRows(proxColumns, p_LcsL, points.data());
    calcRelativeRotationColumns(proxColumns, distColumns, relative);
    // A lean block's R_ProxDist, straight from the two technical frames.
    calcRelativeRotationFromTechnicalColumns(proxColumns, X_LcsAcs.R(), distColumns, R_LcsAcsDist,
                                             fromTechnical);
    std::vector<SimTK::Transform> stored(n);
    storePoseColumns(composed, stored.data());
    for (long f = 0; f < n; ++f) {
        const SimTK::Transform X_GcsAcs = prox[f] * X_LcsAcs;
        expectSamePose(composed, f, X_GcsAcs);
        const SimTK::Vec3 p_GcsL = prox[f] * p_LcsL;
        for (int c = 0; c < 3; ++c) EXPECT_TRUE(isSameBits(points[3 * f + c], p_GcsL[c]));
        const SimTK::Mat33 R_PD = (~prox[f].R() * dist[f].R()).asMat33();
        const SimTK::Mat33 R_PD_Acs = (~X_GcsAcs.R() * (dist[f].R() * R_LcsAcsDist)).asMat33();
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                EXPECT_TRUE(isSameBits(relative.R(i, j)[f], R_PD(i, j))) << "frame " << f;
                EXPECT_TRUE(isSameBits(fromTechnical.R(i, j)[f], R_PD_Acs(i, j))) << "frame " << f;
                EXPECT_TRUE(
                    isSameBits(stored[f].R().asMat33()(i, j), X_GcsAcs.R().asMat33()(i, j)));
            }
    }
}

// Every sequence, rotations from known angles (q2 swept up to and through
// gimbal lock): the column path gives the per-rotation batch's bits, and the
// generating angles where the sequence has them uniquely.
TEST(FrameColumns, SequenceAnglesEqualTheBatchAndRecoverGeneratingAngles) {
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> angle(-170 * kDeg, 170 * kDeg);
    const long n = 203;
    for (const char* axes :
         {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"})
        for (const char* type : {"body-fixed", "space-fixed"}) {
            const RotationSequence sequence = *RotationSequence::parse(axes, type);
            std::vector<SimTK::Vec3> q(n);
            std::vector<SimTK::Mat33> R(n);
            for (long f = 0; f < n; ++f) {
                // q2 from well inside the range to 1e-9 rad of the singularity.
                const double toLock = std::pow(10.0, -9.0 * static_cast<double>(f % 20) / 19);
                const double q2 = sequence.isEuler() ? (f % 2 ? toLock : SimTK::Pi - toLock)
                                                     : (f % 2 ? 1 : -1) * (SimTK::Pi / 2 - toLock);
                const double free2 =
                    sequence.isEuler() ? 5 * kDeg + std::abs(angle(rng)) / 2 : angle(rng) / 2;
                q[f] = SimTK::Vec3(angle(rng), f % 20 == 0 ? free2 : q2, angle(rng));
                R[f] = calcRotationFromAngles(q[f], sequence).asMat33();
            }
            PoseColumns columns;
            columns.resize(n);
            for (long f = 0; f < n; ++f)
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j) columns.R(i, j)[f] = R[f](i, j);
            std::vector<double> got(3 * n), batch(3 * n), scratch;
            calcSequenceAngleColumns(columns, sequence, got.data(), scratch);
            calcSequenceAnglesBatch(R.data(), n, sequence, batch.data(), scratch);
            for (long f = 0; f < 3 * n; ++f)
                ASSERT_TRUE(isSameBits(got[f], batch[f])) << axes << " " << type << " " << f;
            for (long f = 0; f < n; ++f) {
                const SimTK::Vec3 back(got[3 * f], got[3 * f + 1], got[3 * f + 2]);
                // Near the lock only the rotation is determined, not q1 and q3.
                const SimTK::Rotation rebuilt = calcRotationFromAngles(back, sequence);
                EXPECT_LE(test::calcAngleBetween(rebuilt, SimTK::Rotation(R[f], true)), 1e-9 * kDeg)
                    << axes << " " << type << " frame " << f;
                if (f % 20 == 0 || f % 20 == 1) {  // far from the lock: the angles themselves
                    for (int k = 0; k < 3; ++k)
                        EXPECT_NEAR(back[k], q[f][k], 1e-9 * kDeg) << axes << " " << type;
                }
            }
        }
}

// calcAtan2 (libmvec's AVX-512 or AVX2 variant where the processor has one)
// against std::atan2: within 4 ulp, the same special values, and each value
// the same whatever the length of the batch it stands in (a trial cut into
// blocks gives the same bits).
TEST(BulkMath, Atan2IsWithinFourUlpOfStdAtan2AndIndependentOfTheBatch) {
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> y, x;
    const double special[] = {0.0, -0.0, 1.0, -1.0, inf, -inf, kNaN, 1e-310, -1e-300, 1e300};
    for (double a : special)
        for (double b : special) {
            y.push_back(a);
            x.push_back(b);
        }
    for (int i = 0; i < 20000; ++i) {
        y.push_back(u(rng));
        x.push_back(i % 5 == 0 ? 1e-9 * u(rng) : u(rng));
    }
    std::vector<double> out(y.size());
    calcAtan2(y.data(), x.data(), out.data(), y.size());
    for (size_t i = 0; i < y.size(); ++i) {
        const double expected = std::atan2(y[i], x[i]);
        if (std::isnan(expected)) {
            EXPECT_TRUE(std::isnan(out[i])) << i;
            continue;
        }
        if (expected == 0 || std::isinf(expected)) {
            EXPECT_TRUE(isSameBits(out[i], expected)) << "atan2(" << y[i] << ", " << x[i] << ")";
            continue;
        }
        const double ulp = std::nextafter(std::abs(expected), inf) - std::abs(expected);
        EXPECT_LE(std::abs(out[i] - expected), 4 * ulp) << "atan2(" << y[i] << ", " << x[i] << ")";
    }
    // Every batch length up to two vectors and some, starting anywhere.
    for (size_t n = 1; n <= 19; ++n)
        for (size_t start : {0u, 1u, 5u, 100u}) {
            std::vector<double> part(n);
            calcAtan2(y.data() + start, x.data() + start, part.data(), n);
            for (size_t k = 0; k < n; ++k)
                ASSERT_TRUE(isSameBits(part[k], out[start + k])) << n << " " << start << " " << k;
        }
}

}  // namespace
}  // namespace jointkin
