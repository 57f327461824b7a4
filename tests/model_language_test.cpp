// The model language beyond the source document: the least-squares cluster
// fit, weighted / offset / carried landmarks, hip joint centre regressions,
// cross-product axes, continuous angles and the gimbal flag, left models that
// mirror right ones, and the shipped models. Every expected value is built by
// construction: markers are placed at known coordinates of segments with known
// poses, and the expected landmarks, frames and angles are written here from
// those coordinates and the published formulas, never taken from the library.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "jointkin/c3d_reader.h"
#include "jointkin/cluster_fit_frame.h"
#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/kinematics_block.h"
#include "jointkin/model_xml.h"
#include "jointkin/registry.h"
#include "jointkin/three_marker_frame.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using test::replaceFirst;

using test::tol::kExactAngle_deg;
using test::tol::kExactAngle_rad;
using Transform = SimTK::Transform;
using Rotation = SimTK::Rotation;
using Vec3 = SimTK::Vec3;

using jointkin::test::kNaN;
const double kDeg = SimTK::Pi / 180;
/// Positions rebuilt from products of a few unit rotations applied to
/// lengths under 3 m: rounding stays far below a nanometre.
constexpr double kExactLength_m = 1e-12;
/// The least-squares fit and the three-marker rule on the same noise-free
/// markers: both exact up to rounding (the issue asks for <= 1e-12).
constexpr double kFitMatch = 1e-12;
const char* const kInlineFile = "inline.xml";

// ---------------------------------------------------------------------------
// Helpers: trials from segment poses.

MarkerTrial makeEmptyTrial(const std::string& name, long frames) {
    MarkerTrial t;
    t.sourceFile = name;
    for (long f = 0; f < frames; ++f) t.time_s.push_back(0.01 * static_cast<double>(f));
    return t;
}

void addPoint(MarkerTrial& t, const std::string& name, const std::vector<Vec3>& p) {
    Eigen::Matrix3Xd m(3, static_cast<long>(p.size()));
    for (size_t f = 0; f < p.size(); ++f) m.col(static_cast<long>(f)) << p[f][0], p[f][1], p[f][2];
    t.addMarker(name, m);
}

/// A marker `p_local` fixed in a body whose pose is X_GcsBody[f] in each frame.
void addBodyPoint(MarkerTrial& t, const std::string& name, const std::vector<Transform>& X_GcsBody,
                  const Vec3& p_local) {
    std::vector<Vec3> p;
    for (const Transform& X : X_GcsBody) p.push_back(X * p_local);
    addPoint(t, name, p);
}

Transform makeRandomPose(std::mt19937_64& rng, double range_m = 2.0) {
    std::uniform_real_distribution<double> p(-range_m, range_m);
    return Transform(test::makeRandomRotation(rng), Vec3(p(rng), p(rng), p(rng)));
}

Rotation makeRotation(const Vec3& q, SimTK::CoordinateAxis a1, SimTK::CoordinateAxis a2,
                      SimTK::CoordinateAxis a3) {
    return Rotation(q[0], a1) * Rotation(q[1], a2) * Rotation(q[2], a3);
}

/// Body-fixed Z-X-Y, R = Rz(q1) Rx(q2) Ry(q3), the ISB joint coordinate system.
Rotation makeZxy(const Vec3& q) {
    return makeRotation(q, SimTK::ZAxis, SimTK::XAxis, SimTK::YAxis);
}

double calcPositionError(const Vec3& a, const Vec3& b) {
    return (a - b).norm();
}

/// Model text from the registry's point of view: the text with its lines.
Model readInline(const std::string& text) {
    return readModelText(text, kInlineFile);
}

/// 1-based line of the first occurrence of `needle` in `text`.
int findLine(const std::string& text, const std::string& needle) {
    const size_t at = text.find(needle);
    if (at == std::string::npos) {
        ADD_FAILURE() << "'" << needle << "' does not occur in the document";
        return 0;
    }
    return 1 +
           static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

::testing::AssertionResult contains(const std::string& message, const std::string& piece) {
    if (message.find(piece) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "'" << piece << "' is not in the message:\n" << message;
}

// ---------------------------------------------------------------------------
// ClusterFitFrame: the least-squares rule itself.

/// A rigid cluster with marker coordinates in its own body frame.
struct Cluster {
    std::vector<std::string> names;
    std::vector<Vec3> p_Body;
};

Cluster makeFourMarkerCluster() {
    return {{"C1", "C2", "C3", "C4"},
            {Vec3(0, 0, 0), Vec3(0.12, 0.01, 0.0), Vec3(0.02, 0.09, 0.01), Vec3(0.07, 0.05, 0.06)}};
}

MarkerTrial makeClusterTrial(const Cluster& c, const std::vector<Transform>& X_GcsBody,
                             const std::string& name) {
    MarkerTrial t = makeEmptyTrial(name, static_cast<long>(X_GcsBody.size()));
    for (size_t k = 0; k < c.names.size(); ++k) addBodyPoint(t, c.names[k], X_GcsBody, c.p_Body[k]);
    return t;
}

struct RulePoses {
    std::vector<Transform> X_GcsLcs;
    std::vector<unsigned char> flags;
    std::vector<double> rms_m;
};

RulePoses runRule(const TechnicalFrameRule& rule, const MarkerTrial& t) {
    RulePoses r;
    const long n = t.frameCount();
    r.X_GcsLcs.resize(n);
    r.flags.resize(n);
    r.rms_m.resize(n);
    std::vector<const double*> markers;
    for (const std::string& m : rule.markerNames())
        markers.push_back(t.positions[t.findMarker(m)].data());
    rule.calcPosesWithResidual(markers.data(), n, r.X_GcsLcs.data(), r.flags.data(),
                               r.rms_m.data());
    return r;
}

std::shared_ptr<const TechnicalFrameRule> calibrateFit(const Cluster& c,
                                                       const Transform& X_GcsBody0) {
    const ClusterFitFrameRule rule(c.names, c.names[0], c.names[1], c.names[2], 3, 1 * kDeg);
    return rule.calibrate(makeClusterTrial(c, {X_GcsBody0}, "static.synthetic"));
}

/// Expected errors of the linearised fit under isotropic noise sigma per
/// coordinate (n markers, centred coordinates c_i): rotation error vector
/// covariance sigma^2 M^-1, M = sum(|c_i|^2 I - c_i c_i^T); fitted centroid
/// error covariance sigma^2 / n I; E[rms^2] = sigma^2 (3n - 6) / n (3n
/// observations, 6 parameters).
struct FitTheory {
    double meanSquaredAngle_rad2, meanSquaredCentroid_m2, meanSquaredRms_m2;
};

FitTheory calcFitTheory(const std::vector<Vec3>& p, double sigma_m) {
    Vec3 mean(0);
    for (const Vec3& q : p) mean += q / static_cast<double>(p.size());
    SimTK::Mat33 M(0);
    for (const Vec3& q : p) {
        const Vec3 c = q - mean;
        M += SimTK::Mat33(1) * (~c * c) - c * ~c;
    }
    const SimTK::Mat33 Minv = M.invert();
    const double n = static_cast<double>(p.size());
    return {sigma_m * sigma_m * (Minv(0, 0) + Minv(1, 1) + Minv(2, 2)), 3 * sigma_m * sigma_m / n,
            sigma_m * sigma_m * (3 * n - 6) / n};
}

struct FitStats {
    double meanSquaredAngle = 0, meanSquaredCentroid = 0, meanSquaredRms = 0, maxAngle = 0;
    long frames = 0;
};

/// Runs `frames` random poses of the cluster with Gaussian noise sigma, with
/// marker `missing` (or none, -1) absent, and measures the fit against the
/// generating motion. Lcs-independent: the fitted motion from the static
/// posture, X_fit(f) * ~X_fit(static), against X_GcsBody(f) * ~X_GcsBody0.
FitStats measureFitUnderNoise(const Cluster& c, double sigma_m, int missing, long frames,
                              std::mt19937_64& rng) {
    const Transform X_GcsBody0 = makeRandomPose(rng);
    const auto rule = calibrateFit(c, X_GcsBody0);
    const RulePoses atStatic =
        runRule(*rule, makeClusterTrial(c, {X_GcsBody0}, "static.synthetic"));
    std::vector<Transform> X_GcsBody;
    for (long f = 0; f < frames; ++f) X_GcsBody.push_back(makeRandomPose(rng));
    MarkerTrial t = makeClusterTrial(c, X_GcsBody, "noisy.synthetic");
    std::normal_distribution<double> noise(0, sigma_m);
    for (size_t m = 0; m < t.positions.size(); ++m)
        for (long f = 0; f < frames; ++f)
            for (int i = 0; i < 3; ++i)
                t.positions[m](i, f) =
                    static_cast<int>(m) == missing ? kNaN : t.positions[m](i, f) + noise(rng);
    const RulePoses fit = runRule(*rule, t);
    Vec3 centroid(0);
    int present = 0;
    for (size_t k = 0; k < c.p_Body.size(); ++k)
        if (static_cast<int>(k) != missing) {
            centroid += X_GcsBody0 * c.p_Body[k];
            ++present;
        }
    centroid /= present;
    FitStats s;
    for (long f = 0; f < frames; ++f) {
        EXPECT_EQ(fit.flags[f], FrameOk);
        const Transform fitted = fit.X_GcsLcs[f] * ~atStatic.X_GcsLcs[0];
        const Transform truth = X_GcsBody[f] * ~X_GcsBody0;
        const double angle = test::calcAngleBetween(fitted.R(), truth.R());
        s.meanSquaredAngle += angle * angle;
        s.maxAngle = std::max(s.maxAngle, angle);
        s.meanSquaredCentroid += (fitted * centroid - truth * centroid).normSqr();
        s.meanSquaredRms += fit.rms_m[f] * fit.rms_m[f];
    }
    s.frames = frames;
    s.meanSquaredAngle /= static_cast<double>(frames);
    s.meanSquaredCentroid /= static_cast<double>(frames);
    s.meanSquaredRms /= static_cast<double>(frames);
    return s;
}

TEST(ClusterFit, RecoversAKnownPoseUnderNoiseWithinTheTheoreticalSpread) {
    // 1 mm noise per coordinate on a 4-marker cluster about 12 cm across.
    // With 5000 frames each mean square has a relative standard error of at
    // most sqrt(2 / 5000) = 2 %, so 10 % is a 5-sigma band around the theory.
    const Cluster c = makeFourMarkerCluster();
    const double sigma = 0.001;
    std::mt19937_64 rng(11);
    for (int missing : {-1, 2}) {
        std::vector<Vec3> present;
        for (size_t k = 0; k < c.p_Body.size(); ++k)
            if (static_cast<int>(k) != missing) present.push_back(c.p_Body[k]);
        const FitTheory theory = calcFitTheory(present, sigma);
        const FitStats s = measureFitUnderNoise(c, sigma, missing, 5000, rng);
        std::printf(
            "[ fit     ] %zu markers, sigma 1 mm: RMS rotation error %.4f deg (theory %.4f), max "
            "%.4f deg; RMS centroid error %.4f mm (theory %.4f); RMS residual %.4f mm (theory "
            "%.4f)\n",
            present.size(), std::sqrt(s.meanSquaredAngle) / kDeg,
            std::sqrt(theory.meanSquaredAngle_rad2) / kDeg, s.maxAngle / kDeg,
            1000 * std::sqrt(s.meanSquaredCentroid),
            1000 * std::sqrt(theory.meanSquaredCentroid_m2), 1000 * std::sqrt(s.meanSquaredRms),
            1000 * std::sqrt(theory.meanSquaredRms_m2));
        EXPECT_NEAR(s.meanSquaredAngle / theory.meanSquaredAngle_rad2, 1, 0.10) << missing;
        EXPECT_NEAR(s.meanSquaredCentroid / theory.meanSquaredCentroid_m2, 1, 0.10) << missing;
        EXPECT_NEAR(s.meanSquaredRms / theory.meanSquaredRms_m2, 1, 0.10) << missing;
        // No outliers: 6 standard deviations of the largest axis is generous.
        EXPECT_LT(s.maxAngle, 6 * std::sqrt(theory.meanSquaredAngle_rad2)) << missing;
    }
}

TEST(ClusterFit, AnyThreeOfFourMarkersGiveTheExactPose) {
    const Cluster c = makeFourMarkerCluster();
    std::mt19937_64 rng(12);
    const Transform X_GcsBody0 = makeRandomPose(rng);
    const auto rule = calibrateFit(c, X_GcsBody0);
    const RulePoses atStatic = runRule(*rule, makeClusterTrial(c, {X_GcsBody0}, "s"));
    EXPECT_LT(atStatic.rms_m[0], kExactLength_m);
    std::vector<Transform> X_GcsBody;
    for (int f = 0; f < 40; ++f) X_GcsBody.push_back(makeRandomPose(rng));
    MarkerTrial t = makeClusterTrial(c, X_GcsBody, "gaps.synthetic");
    // Frame f lacks marker f % 5 (4: none); frames 30.. lack two markers.
    for (int f = 0; f < 40; ++f) {
        if (f % 5 < 4) t.positions[f % 5].col(f).setConstant(kNaN);
        if (f >= 30) t.positions[(f + 1) % 4](1, f) = kNaN;  // one coordinate is enough
    }
    const RulePoses fit = runRule(*rule, t);
    for (int f = 0; f < 40; ++f) {
        if (f >= 30 && f % 5 < 4 && (f + 1) % 4 != f % 5) {
            EXPECT_EQ(fit.flags[f], FrameMissingMarker) << f;
            EXPECT_TRUE(std::isnan(fit.rms_m[f])) << f;
            EXPECT_TRUE(std::isnan(fit.X_GcsLcs[f].p()[0])) << f;
            continue;
        }
        ASSERT_EQ(fit.flags[f], FrameOk) << f;
        const Transform fitted = fit.X_GcsLcs[f] * ~atStatic.X_GcsLcs[0];
        const Transform truth = X_GcsBody[f] * ~X_GcsBody0;
        EXPECT_TRUE(test::rotationsNear(fitted.R(), truth.R(), kFitMatch)) << f;
        EXPECT_LT(calcPositionError(fitted.p(), truth.p()), kExactLength_m) << f;
        EXPECT_LT(fit.rms_m[f], kExactLength_m) << f;
    }
}

TEST(ClusterFit, MatchesTheThreeMarkerRuleOnExactData) {
    // Three markers: the fit of ClusterFitFrame(A B C) against
    // ThreeMarkerFrame(A, B, C). Four markers: the fit against the
    // three-marker rule of its reference markers.
    std::mt19937_64 rng(13);
    const Cluster four = makeFourMarkerCluster();
    const Cluster three{{"C1", "C2", "C3"}, {four.p_Body[0], four.p_Body[1], four.p_Body[2]}};
    const ThreeMarkerFrameRule reference("C1", "C2", "C3", 1 * kDeg);
    double worstAngle = 0, worstPosition = 0;
    for (const Cluster* c : {&three, &four}) {
        const Transform X_GcsBody0 = makeRandomPose(rng);
        const auto rule = calibrateFit(*c, X_GcsBody0);
        std::vector<Transform> X_GcsBody;
        for (int f = 0; f < 500; ++f) X_GcsBody.push_back(makeRandomPose(rng));
        const MarkerTrial t = makeClusterTrial(*c, X_GcsBody, "exact.synthetic");
        const RulePoses fit = runRule(*rule, t);
        const RulePoses exact = runRule(reference, t);
        for (int f = 0; f < 500; ++f) {
            ASSERT_EQ(fit.flags[f], FrameOk);
            ASSERT_EQ(exact.flags[f], FrameOk);
            EXPECT_TRUE(std::isnan(exact.rms_m[f]));  // the three-marker rule fits nothing
            worstAngle = std::max(
                worstAngle, test::calcAngleBetween(fit.X_GcsLcs[f].R(), exact.X_GcsLcs[f].R()));
            worstPosition = std::max(worstPosition,
                                     calcPositionError(fit.X_GcsLcs[f].p(), exact.X_GcsLcs[f].p()));
        }
    }
    std::printf("[ fit     ] vs three-marker rule on exact data: %.3g rad, %.3g m\n", worstAngle,
                worstPosition);
    EXPECT_LE(worstAngle, kFitMatch);
    EXPECT_LE(worstPosition, kFitMatch);
}

TEST(ClusterFit, NeverReturnsAReflection) {
    // The measured cluster is the mirror image of the reference: the best
    // fit without det R = +1 would be the mirror itself with zero residual.
    const Cluster c = makeFourMarkerCluster();
    std::mt19937_64 rng(14);
    const auto rule = calibrateFit(c, Transform());
    MarkerTrial t = makeClusterTrial(c, {Transform()}, "mirror.synthetic");
    for (Eigen::Matrix3Xd& p : t.positions) p.row(0) *= -1;
    const RulePoses fit = runRule(*rule, t);
    ASSERT_EQ(fit.flags[0], FrameOk);
    EXPECT_NEAR(SimTK::det(fit.X_GcsLcs[0].R().asMat33()), 1, 1e-12);
    EXPECT_GT(fit.rms_m[0], 0.005);  // a rotation cannot reach a mirror image
}

TEST(ClusterFit, CollinearMarkersAreDegenerateAndTheUncalibratedRuleIsItsReference) {
    const Cluster c{{"C1", "C2", "C3", "C4"},
                    {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0), Vec3(0.2, 0, 0)}};
    std::mt19937_64 rng(15);
    const Transform X0 = makeRandomPose(rng);
    const auto rule = calibrateFit(c, X0);
    MarkerTrial t = makeClusterTrial(c, {X0, X0}, "line.synthetic");
    t.positions[2].col(1).setConstant(kNaN);  // C1, C2, C4 remain: on a line
    const RulePoses fit = runRule(*rule, t);
    EXPECT_EQ(fit.flags[0], FrameOk);
    EXPECT_EQ(fit.flags[1], FrameDegenerate);
    EXPECT_TRUE(std::isnan(fit.rms_m[1]));

    const ClusterFitFrameRule uncalibrated(c.names, "C2", "C1", "C3", 3, 1 * kDeg);
    EXPECT_FALSE(uncalibrated.isCalibrated());
    const RulePoses a = runRule(uncalibrated, t);
    const RulePoses b = runRule(ThreeMarkerFrameRule("C2", "C1", "C3", 1 * kDeg), t);
    EXPECT_EQ(a.flags, b.flags);
    EXPECT_TRUE(test::rotationsNear(a.X_GcsLcs[0].R(), b.X_GcsLcs[0].R(), 1e-15));
}

// ---------------------------------------------------------------------------
// Landmarks and axes on a small model whose every frame is known.

// Segment a: ThreeMarkerFrame A1 A2 A3 and an Acs that is a's body frame
// (origin A1 at 0, x to A2, y to A3). Segment b: a 4-marker ClusterFitFrame,
// its Acs origin at the virtual point V, axes b's body axes.
const char* const kLandmarkModel = R"(<?xml version="1.0"?>
<JointkinModel name="landmarks">
  <Landmarks>
    <WeightedPoint name="W" points="A1 A2 A4" weights="0.2 0.5 0.3" segment="a"/>
    <OffsetPoint name="OT" segment="a" frame="technical" from="A2" offset_m="0.01 0.02 -0.03"/>
    <OffsetPoint name="OA" segment="a" frame="anatomical" offset_m="0.05 -0.04 0.02"/>
    <Midpoint name="V" points="P1 P2" segment="a"/>
    <OffsetPoint name="OB" segment="b" frame="anatomical" from="V" offset_m="0 0 0.1"/>
    <Midpoint name="STATIC_ONLY" points="A3 A4"/>
  </Landmarks>
  <Segment name="a">
    <TechnicalFrame>
      <ThreeMarkerFrame origin="A1" axis="A2" plane="A3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="A1">
      <PrimaryAxis axis="x" from="A1" to="A2"/>
      <SecondaryAxis axis="y" from="A1" to="A3"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="b">
    <TechnicalFrame>
      <ClusterFitFrame markers="B1 B2 B3 B4" origin="B1" axis="B2" plane="B3" min_markers="3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="V">
      <PrimaryCrossAxis axis="z" first_from="B1" first_to="B2" second_from="B1" second_to="B3"/>
      <SecondaryAxis axis="x" from="B1" to="B4"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="c">
    <TechnicalFrame>
      <ThreeMarkerFrame origin="B1" axis="B2" plane="B3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="B1">
      <PrimaryAxis axis="y" from="B1" to="B3"/>
      <SecondaryCrossAxis axis="x" first_from="B1" first_to="B3" second_from="B1" second_to="B5"/>
    </AnatomicalFrame>
  </Segment>
  <Joint name="j" proximal="a" distal="b" side="none">
    <AngleSet name="xyz" sequence="XYZ" continuous="false">
      <Angle rotation="1" name="q1" sign="1"/>
      <Angle rotation="2" name="q2" sign="1"/>
      <Angle rotation="3" name="q3" sign="1"/>
    </AngleSet>
  </Joint>
</JointkinModel>
)";

// Body coordinates. a: A1 origin, A2 on x, A3 on y. b: B4 in the x-z plane
// (so the secondary x, orthogonalised against z = x_b cross y_b, is x_b), B5
// in the y-z plane (y_b cross (B5 - B1) is along +x_b).
const Vec3 kA1(0, 0, 0), kA2(0.12, 0, 0), kA3(0, 0.09, 0), kA4(0.05, 0.04, 0.07);
const Vec3 kP1(0.20, -0.03, 0.04), kP2(0.16, 0.05, 0.10);  // pointer tips, static trial only
const Vec3 kB1(0, 0, 0), kB2(0.1, 0, 0), kB3(0, 0.1, 0), kB4(0.1, 0, 0.05), kB5(0, 0.02, 0.1);

MarkerTrial makeLandmarkTrial(const std::vector<Transform>& X_GcsA,
                              const std::vector<Transform>& X_GcsB, bool isStatic) {
    MarkerTrial t = makeEmptyTrial(isStatic ? "static.synthetic" : "dynamic.synthetic",
                                   static_cast<long>(X_GcsA.size()));
    const std::pair<const char*, Vec3> a[] = {{"A1", kA1}, {"A2", kA2}, {"A3", kA3}, {"A4", kA4}};
    const std::pair<const char*, Vec3> b[] = {
        {"B1", kB1}, {"B2", kB2}, {"B3", kB3}, {"B4", kB4}, {"B5", kB5}};
    for (const auto& m : a) addBodyPoint(t, m.first, X_GcsA, m.second);
    for (const auto& m : b) addBodyPoint(t, m.first, X_GcsB, m.second);
    if (isStatic) {
        addBodyPoint(t, "P1", X_GcsA, kP1);
        addBodyPoint(t, "P2", X_GcsA, kP2);
    }
    return t;
}

TEST(Landmarks, WeightedOffsetAndVirtualPointsAreExactAndFollowTheirCluster) {
    const Model model = readInline(kLandmarkModel);
    std::mt19937_64 rng(21);
    const Transform X_GcsA0 = makeRandomPose(rng), X_GcsB0 = makeRandomPose(rng);
    const Calibration calibration =
        calcCalibration(model, makeLandmarkTrial({X_GcsA0}, {X_GcsB0}, true));

    // Expected positions in a's body frame, from the construction:
    // W = 0.2 A1 + 0.5 A2 + 0.3 A4. OT: a's Lcs (three-marker rule on A1, A2,
    // A3) has x = x_a, y = unit(y_a cross x_a) = -z_a, z = x cross y = y_a, so
    // the offset (u, v, w) in it is (u, w, -v) in a's body frame. OA: a's Acs
    // is a's body frame. V: the pointers' midpoint.
    const Vec3 W = 0.2 * kA1 + 0.5 * kA2 + 0.3 * kA4;
    const Vec3 OT = kA2 + Vec3(0.01, -0.03, -0.02);
    const Vec3 OA(0.05, -0.04, 0.02);
    const Vec3 V = (kP1 + kP2) / 2;
    // OB: V plus 0.1 m along b's Acs z, which is b's body z (x_b cross y_b).
    const Vec3 OB_Gcs0 = X_GcsA0 * V + X_GcsB0.R() * Vec3(0, 0, 0.1);
    const std::map<std::string, Vec3> expectedStatic = {
        {"W", X_GcsA0 * W}, {"OT", X_GcsA0 * OT}, {"OA", X_GcsA0 * OA},
        {"V", X_GcsA0 * V}, {"OB", OB_Gcs0},      {"STATIC_ONLY", X_GcsA0 * ((kA3 + kA4) / 2)}};
    for (const auto& [name, p] : expectedStatic) {
        const int l = model.findLandmark(name);
        ASSERT_GE(l, 0) << name;
        const Vec3 got(calibration.landmarkValues_m[3 * l], calibration.landmarkValues_m[3 * l + 1],
                       calibration.landmarkValues_m[3 * l + 2]);
        EXPECT_LT(calcPositionError(got, p), kExactLength_m) << name;
    }
    // b's Acs: origin V, axes b's body axes (primary z as a cross product,
    // secondary x); c's Acs: b's body axes again (primary y, secondary x as
    // a cross product), origin B1.
    const SegmentCalibration& b = calibration.segments[1];
    EXPECT_TRUE(test::rotationsNear(b.X_GcsAcs.R(), X_GcsB0.R(), kExactAngle_rad));
    EXPECT_LT(calcPositionError(b.X_GcsAcs.p(), X_GcsA0 * V), kExactLength_m);
    EXPECT_LT(b.fitResidual_m, kExactLength_m);
    EXPECT_TRUE(std::isnan(calibration.segments[0].fitResidual_m));
    const SegmentCalibration& c = calibration.segments[2];
    EXPECT_TRUE(test::rotationsNear(c.X_GcsAcs.R(), X_GcsB0.R(), kExactAngle_rad));

    // Carried landmarks through rigid motion (no pointers in the dynamic trial).
    std::vector<Transform> X_GcsA, X_GcsB;
    for (int f = 0; f < 60; ++f) {
        X_GcsA.push_back(makeRandomPose(rng));
        X_GcsB.push_back(makeRandomPose(rng));
    }
    MarkerTrial trial = makeLandmarkTrial(X_GcsA, X_GcsB, false);
    trial.positions[trial.findMarker("A2")].col(7).setConstant(kNaN);  // a not built in frame 7
    trial.positions[trial.findMarker("B4")].col(9).setConstant(kNaN);  // b fits 3 of 4 in frame 9
    const TrialKinematics k = calcTrialKinematics(model, calibration, trial);
    ASSERT_EQ(k.landmarks.size(), 5u);  // W, OT, OA, V (by a) and OB (by b), in model order
    const Vec3 OB_B = ~X_GcsB0 * OB_Gcs0;
    const std::map<std::string, std::pair<int, Vec3>> carried = {
        {"W", {0, W}}, {"OT", {0, OT}}, {"OA", {0, OA}}, {"V", {0, V}}, {"OB", {1, OB_B}}};
    for (const LandmarkTrack& track : k.landmarks) {
        const std::string& name = model.landmarks[track.landmark].name;
        ASSERT_TRUE(carried.count(name)) << name;
        EXPECT_EQ(track.segment, carried.at(name).first) << name;
        for (int f = 0; f < 60; ++f) {
            const Eigen::Vector3d got = track.p_GcsL.col(f);
            if (track.segment == 0 && f == 7) {
                EXPECT_TRUE(got.array().isNaN().all()) << name;
                continue;
            }
            const Transform& X = track.segment == 0 ? X_GcsA[f] : X_GcsB[f];
            EXPECT_LT(calcPositionError(Vec3(got[0], got[1], got[2]), X * carried.at(name).second),
                      kExactLength_m)
                << name << " frame " << f;
        }
    }
    EXPECT_EQ(k.segments[0].flags[7], FrameMissingMarker);
    EXPECT_EQ(k.segments[1].flags[9], FrameOk);
    EXPECT_LT(k.segments[1].fitResidual_m[9], kExactLength_m);
    EXPECT_TRUE(std::isnan(k.segments[0].fitResidual_m[9]));  // three-marker rule: no fit
    EXPECT_TRUE(k.joints[0].isValid(9));
    EXPECT_FALSE(k.joints[0].isValid(7));
}

/// A pelvis built in its ISB frame (X anterior, Y cranial, Z right, origin at
/// the ASIS midpoint): pelvic width PW, depth PD, PSIS 2 * s apart.
struct Pelvis {
    double PW = 0.26, PD = 0.16, s = 0.04;
    Vec3 rightAsis() const { return {0, 0, PW / 2}; }
    Vec3 leftAsis() const { return {0, 0, -PW / 2}; }
    Vec3 rightPsis() const { return {-PD, 0, s}; }
    Vec3 leftPsis() const { return {-PD, 0, -s}; }
};

void addPelvis(MarkerTrial& t, const Pelvis& p, const std::vector<Transform>& X_GcsPelvis,
               const std::string& prefixRight = "R", const std::string& prefixLeft = "L") {
    addBodyPoint(t, prefixRight + "ASI", X_GcsPelvis, p.rightAsis());
    addBodyPoint(t, prefixLeft + "ASI", X_GcsPelvis, p.leftAsis());
    addBodyPoint(t, prefixRight + "PSI", X_GcsPelvis, p.rightPsis());
    addBodyPoint(t, prefixLeft + "PSI", X_GcsPelvis, p.leftPsis());
}

TEST(Landmarks, HipJointCentreRegressionsGiveThePublishedOffsets) {
    const std::string text = R"(<?xml version="1.0"?>
<JointkinModel name="hjc">
  <Landmarks>
    <Midpoint name="MID_ASIS" points="RASI LASI"/>
    <Midpoint name="MID_PSIS" points="RPSI LPSI"/>
    <HipJointCentre name="RB" method="bell" side="right" asis_right="RASI" asis_left="LASI" psis_right="RPSI" psis_left="LPSI"/>
    <HipJointCentre name="LB" method="bell" side="left" asis_right="RASI" asis_left="LASI" psis_right="RPSI" psis_left="LPSI"/>
    <HipJointCentre name="RH" method="harrington" side="right" asis_right="RASI" asis_left="LASI" psis_right="RPSI" psis_left="LPSI" segment="pelvis"/>
    <HipJointCentre name="LH" method="harrington" side="left" asis_right="RASI" asis_left="LASI" psis_right="RPSI" psis_left="LPSI" segment="pelvis"/>
  </Landmarks>
  <Segment name="pelvis">
    <TechnicalFrame>
      <ClusterFitFrame markers="RASI LASI RPSI LPSI" origin="RASI" axis="LASI" plane="RPSI"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="MID_ASIS">
      <PrimaryAxis axis="z" from="LASI" to="RASI"/>
      <SecondaryAxis axis="x" from="MID_PSIS" to="MID_ASIS"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="copy">
    <TechnicalFrame>
      <ThreeMarkerFrame origin="LASI" axis="RASI" plane="LPSI"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="MID_ASIS">
      <PrimaryAxis axis="z" from="LASI" to="RASI"/>
      <SecondaryAxis axis="x" from="MID_PSIS" to="MID_ASIS"/>
    </AnatomicalFrame>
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
    const Model model = readInline(text);
    const Pelvis pelvis;
    std::mt19937_64 rng(22);
    const Transform X_GcsPelvis0 = makeRandomPose(rng);
    MarkerTrial s = makeEmptyTrial("static.synthetic", 1);
    addPelvis(s, pelvis, {X_GcsPelvis0});
    const Calibration calibration = calcCalibration(model, s);
    // The model's ISB pelvis is the constructed one.
    EXPECT_TRUE(test::rotationsNear(calibration.segments[0].X_GcsAcs.R(), X_GcsPelvis0.R(),
                                    kExactAngle_rad));
    EXPECT_LT(calcPositionError(calibration.segments[0].X_GcsAcs.p(), X_GcsPelvis0.p()),
              kExactLength_m);

    // Bell et al. 1990 (J Biomech 23:617): (-0.19, -0.30, +-0.36) PW.
    // Harrington et al. 2007 (J Biomech 40:595), mm: x = -0.24 PD - 9.9,
    // y = -0.30 PW - 10.9, z = +-(0.33 PW + 7.3).
    const double PW = pelvis.PW, PD = pelvis.PD;
    const std::map<std::string, Vec3> expected = {
        {"RB", Vec3(-0.19 * PW, -0.30 * PW, 0.36 * PW)},
        {"LB", Vec3(-0.19 * PW, -0.30 * PW, -0.36 * PW)},
        {"RH", Vec3(-0.24 * PD - 0.0099, -0.30 * PW - 0.0109, 0.33 * PW + 0.0073)},
        {"LH", Vec3(-0.24 * PD - 0.0099, -0.30 * PW - 0.0109, -(0.33 * PW + 0.0073))}};
    for (const auto& [name, p_Pelvis] : expected) {
        const int l = model.findLandmark(name);
        const Vec3 got(calibration.landmarkValues_m[3 * l], calibration.landmarkValues_m[3 * l + 1],
                       calibration.landmarkValues_m[3 * l + 2]);
        const Vec3 got_Pelvis = ~X_GcsPelvis0 * got;
        std::printf("[ hjc     ] %s in the pelvis frame: %.2f %.2f %.2f mm\n", name.c_str(),
                    1000 * got_Pelvis[0], 1000 * got_Pelvis[1], 1000 * got_Pelvis[2]);
        EXPECT_LT(calcPositionError(got_Pelvis, p_Pelvis), kExactLength_m) << name;
    }

    // The Harrington centres ride with the pelvis cluster, one PSIS missing.
    std::vector<Transform> X_GcsPelvis;
    for (int f = 0; f < 20; ++f) X_GcsPelvis.push_back(makeRandomPose(rng));
    MarkerTrial d = makeEmptyTrial("dynamic.synthetic", 20);
    addPelvis(d, pelvis, X_GcsPelvis);
    d.positions[d.findMarker("LPSI")].col(5).setConstant(kNaN);
    const TrialKinematics k = calcTrialKinematics(model, calibration, d);
    ASSERT_EQ(k.landmarks.size(), 2u);
    for (const LandmarkTrack& track : k.landmarks) {
        const Vec3& p_Pelvis = expected.at(model.landmarks[track.landmark].name);
        for (int f = 0; f < 20; ++f) {
            const Eigen::Vector3d got = track.p_GcsL.col(f);
            EXPECT_LT(calcPositionError(Vec3(got[0], got[1], got[2]), X_GcsPelvis[f] * p_Pelvis),
                      kExactLength_m)
                << f;
        }
    }
}

// ---------------------------------------------------------------------------
// Continuous angles and the gimbal flag.

// Two bodies whose Acs are their body frames (origin at marker 1, x to marker
// 2, y to marker 3); the joint is b in a.
const char* const kSpinModel = R"(<?xml version="1.0"?>
<JointkinModel name="spin">
  <Segment name="a">
    <TechnicalFrame><ThreeMarkerFrame origin="A1" axis="A2" plane="A3"/></TechnicalFrame>
    <AnatomicalFrame origin="A1">
      <PrimaryAxis axis="x" from="A1" to="A2"/>
      <SecondaryAxis axis="y" from="A1" to="A3"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="b">
    <TechnicalFrame><ThreeMarkerFrame origin="B1" axis="B2" plane="B3"/></TechnicalFrame>
    <AnatomicalFrame origin="B1">
      <PrimaryAxis axis="x" from="B1" to="B2"/>
      <SecondaryAxis axis="y" from="B1" to="B3"/>
    </AnatomicalFrame>
  </Segment>
  <Joint name="j" proximal="a" distal="b" side="none">
    <AngleSet name="xyz" sequence="XYZ" continuous="true" gimbal_margin_deg="1">
      <Angle rotation="1" name="q1" sign="1"/>
      <Angle rotation="2" name="q2" sign="1"/>
      <Angle rotation="3" name="q3" sign="-1" offset_deg="10"/>
    </AngleSet>
    <AngleSet name="xyz_raw" sequence="XYZ" gimbal_margin_deg="1">
      <Angle rotation="1" name="q1" sign="1"/>
      <Angle rotation="2" name="q2" sign="1"/>
      <Angle rotation="3" name="q3" sign="1"/>
    </AngleSet>
    <AngleSet name="zxz" sequence="ZXZ" continuous="true" gimbal_margin_deg="1">
      <Angle rotation="1" name="q1" sign="1"/>
      <Angle rotation="2" name="q2" sign="1"/>
      <Angle rotation="3" name="q3" sign="1"/>
    </AngleSet>
    <AngleSet name="zxz_raw" sequence="ZXZ" gimbal_margin_deg="1">
      <Angle rotation="1" name="q1" sign="1"/>
      <Angle rotation="2" name="q2" sign="1"/>
      <Angle rotation="3" name="q3" sign="1"/>
    </AngleSet>
    <AngleSet name="xyz_space" sequence="XYZ" rotation_type="space-fixed" continuous="true">
      <Angle rotation="1" name="q1" sign="1"/>
      <Angle rotation="2" name="q2" sign="1"/>
      <Angle rotation="3" name="q3" sign="1"/>
    </AngleSet>
  </Joint>
</JointkinModel>
)";
enum SpinSet { kXyz = 0, kXyzRaw = 1, kZxz = 2, kZxzRaw = 3, kXyzSpace = 4 };

MarkerTrial makeSpinTrial(const std::vector<Transform>& X_GcsA,
                          const std::vector<Transform>& X_GcsB, const std::string& name) {
    MarkerTrial t = makeEmptyTrial(name, static_cast<long>(X_GcsA.size()));
    const Vec3 local[3] = {Vec3(0), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0)};
    for (int k = 0; k < 3; ++k) {
        addBodyPoint(t, "A" + std::to_string(k + 1), X_GcsA, local[k]);
        addBodyPoint(t, "B" + std::to_string(k + 1), X_GcsB, local[k]);
    }
    return t;
}

struct SpinRun {
    TrialKinematics k;
    std::vector<Vec3> q;  ///< generating angles, radians
    Calibration calibration;
    MarkerTrial trial;
};

/// b turns in a by R(q(f)) = makeJoint(q(f)); a moves anywhere in the lab.
SpinRun runSpin(const Model& model, std::mt19937_64& rng, int frames,
                const std::function<Vec3(double)>& angles_deg,
                const std::function<Rotation(const Vec3&)>& makeJoint,
                const std::function<void(MarkerTrial&)>& edit = {}) {
    // Within 0.5 m of the lab origin the markers' rounding stays below 1e-16 m.
    const Transform X0 = makeRandomPose(rng, 0.5);
    SpinRun run;
    run.calibration = calcCalibration(model, makeSpinTrial({X0}, {X0}, "static.synthetic"));
    std::vector<Transform> X_GcsA, X_GcsB;
    for (int f = 0; f < frames; ++f) {
        run.q.push_back(angles_deg(static_cast<double>(f) / (frames - 1)) * kDeg);
        X_GcsA.push_back(makeRandomPose(rng, 0.5));
        X_GcsB.push_back(X_GcsA.back() * Transform(makeJoint(run.q.back()), Vec3(0.01, 0, 0)));
    }
    run.trial = makeSpinTrial(X_GcsA, X_GcsB, "spin.synthetic");
    if (edit) edit(run.trial);
    run.k = calcTrialKinematics(model, run.calibration, run.trial);
    return run;
}

double calcLargestStep(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& a) {
    double largest = 0;
    for (long f = 1; f < a.rows(); ++f)
        for (int c = 0; c < 3; ++c)
            if (std::isfinite(a(f, c)) && std::isfinite(a(f - 1, c)))
                largest = std::max(largest, std::abs(a(f, c) - a(f - 1, c)));
    return largest;
}

/// Body-fixed XYZ over 200 frames: q3 from -30 to 510 deg (past +180 at
/// frame 77), q1 and q2 swing; b is missing in frames 60-70.
SpinRun runWrappingSpinWithGap(const Model& model, std::mt19937_64& rng) {
    return runSpin(
        model, rng, 200,
        [](double t) { return Vec3(25 * std::sin(5 * t), 30 * std::cos(3 * t), -30 + 540 * t); },
        [](const Vec3& q) { return makeRotation(q, SimTK::XAxis, SimTK::YAxis, SimTK::ZAxis); },
        [](MarkerTrial& t) {
            for (long f = 60; f <= 70; ++f)
                t.positions[t.findMarker("B2")].col(f).setConstant(kNaN);
        });
}

TEST(Continuity, ASpinPastHalfATurnStaysSmoothAndEqualsTheGeneratingAngles) {
    const Model model = readInline(kSpinModel);
    std::mt19937_64 rng(31);
    // Body-fixed XYZ: q3 turns 1.5 times, q1 and q2 swing. Frames 60-70 have
    // no b (a gap), after which the angles continue from frame 59.
    const SpinRun run = runWrappingSpinWithGap(model, rng);
    const auto& xyz = run.k.joints[0].sets[kXyz];
    const auto& raw = run.k.joints[0].sets[kXyzRaw];
    double worst = 0;
    for (int f = 0; f < 200; ++f) {
        if (f >= 60 && f <= 70) {
            EXPECT_TRUE(std::isnan(xyz(f, 0)));
            continue;
        }
        worst =
            std::max({worst, std::abs(xyz(f, 0) - run.q[f][0]), std::abs(xyz(f, 1) - run.q[f][1]),
                      std::abs(xyz(f, 2) - (-run.q[f][2] + 10 * kDeg))});
    }
    std::printf(
        "[ spin    ] XYZ q3 over 540 deg: largest step %.2f deg continuous, %.2f deg raw; "
        "worst error %.3g deg\n",
        calcLargestStep(xyz) / kDeg, calcLargestStep(raw) / kDeg, worst / kDeg);
    EXPECT_LT(worst, kExactAngle_rad);
    EXPECT_GT(calcLargestStep(raw), 300 * kDeg);  // the principal angles wrap
    EXPECT_LT(calcLargestStep(xyz), 3 * kDeg);    // 2.7 deg per frame at most
    EXPECT_LT(std::abs(xyz(199, 2) - (-510 * kDeg + 10 * kDeg)), kExactAngle_rad);

    // Space-fixed XYZ, R = Rz(q3) Ry(q2) Rx(q1): q1 from 150 deg past 550.
    const SpinRun space = runSpin(
        model, rng, 200, [](double t) { return Vec3(150 + 400 * t, 20 * std::sin(4 * t), 40 * t); },
        [](const Vec3& q) {
            return makeRotation(Vec3(q[2], q[1], q[0]), SimTK::ZAxis, SimTK::YAxis, SimTK::XAxis);
        });
    worst = 0;
    for (int f = 0; f < 200; ++f)
        for (int c = 0; c < 3; ++c)
            worst =
                std::max(worst, std::abs(space.k.joints[0].sets[kXyzSpace](f, c) - space.q[f][c]));
    EXPECT_LT(worst, kExactAngle_rad);
}

// Bit for bit, including where NaN stands.
bool isSameBits(const double* a, const double* b, size_t n) {
    return std::memcmp(a, b, n * sizeof(double)) == 0;
}

TEST(Continuity, BlocksAndThreadsGiveTheOneBlockResultBitForBit) {
    const Model model = readInline(kSpinModel);
    std::mt19937_64 rng(33);
    // q3 passes +180 deg at frame 77; b is missing in frames 60-70, so with
    // 64-frame blocks the last valid frame before the gap (59) lies in the
    // block before the wrap, and continuity must come across the boundary.
    const SpinRun run = runWrappingSpinWithGap(model, rng);
    TrialKinematics one;
    calcTrialKinematics(model, run.calibration, run.trial, one, {}, StreamOptions{200, 1});
    const auto& xyz = one.joints[0].sets[kXyz];
    for (int f = 0; f < 200; ++f) {
        if (f >= 60 && f <= 70) continue;
        ASSERT_NEAR(xyz(f, 2), -run.q[f][2] + 10 * kDeg, kExactAngle_rad) << "frame " << f;
    }

    const StreamOptions cases[] = {{64, 1}, {64, 2}, {7, 2}, {1, 1}, {13, 3}, {1000, 2}};
    for (const StreamOptions& o : cases) {
        TrialKinematics k;
        calcTrialKinematics(model, run.calibration, run.trial, k, {}, o);
        const std::string where = std::to_string(o.blockFrames) + "-frame blocks, " +
                                  std::to_string(o.threads) + " threads";
        for (size_t s = 0; s < one.joints[0].sets.size(); ++s)
            EXPECT_TRUE(isSameBits(k.joints[0].sets[s].data(), one.joints[0].sets[s].data(), 600))
                << where << ", angle set " << s;
        EXPECT_EQ(k.joints[0].flags, one.joints[0].flags) << where;
        for (size_t s = 0; s < one.segments.size(); ++s) {
            EXPECT_EQ(k.segments[s].flags, one.segments[s].flags) << where;
            EXPECT_TRUE(isSameBits(k.segments[s].fitResidual_m.data(),
                                   one.segments[s].fitResidual_m.data(), 200))
                << where;
            for (long f = 0; f < 200; ++f)
                ASSERT_TRUE(isSameBits(&k.segments[s].X_GcsAcs[f].R().asMat33()(0, 0),
                                       &one.segments[s].X_GcsAcs[f].R().asMat33()(0, 0), 12))
                    << where << ", segment " << s << " frame " << f;
        }
    }
}

TEST(Continuity, WorkersPlacedAndHeldBackGiveTheOneBlockResultBitForBit) {
    // A run places each block worker from the caller's thread and may hold
    // one back until the trial's digest is done (run/subject_pipeline.cpp):
    // here worker 1 waits 30 ms (the others most likely take every block
    // meanwhile, and it finds none left); worker 2 computes beside the caller.
    const Model model = readInline(kSpinModel);
    std::mt19937_64 rng(33);
    const SpinRun run = runWrappingSpinWithGap(model, rng);
    TrialKinematics one, held;
    calcTrialKinematics(model, run.calibration, run.trial, one, {}, StreamOptions{200, 1});
    const std::thread::id caller = std::this_thread::get_id();
    std::mutex mutex;
    std::vector<int> placed, started;
    bool placedOnCaller = true, startedOnWorker = true;
    StreamOptions options{7, 3};
    // A worker waits until it is placed: none has begun while its placing
    // takes 5 ms.
    bool begunBeforePlaced = false;
    options.placeWorker = [&](std::thread& worker, int index) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::lock_guard<std::mutex> lock(mutex);
        placed.push_back(index);
        placedOnCaller = placedOnCaller && std::this_thread::get_id() == caller &&
                         worker.get_id() != caller && worker.joinable();
        begunBeforePlaced =
            begunBeforePlaced || std::find(started.begin(), started.end(), index) != started.end();
    };
    options.beforeFirstBlock = [&](int index) {
        {
            std::lock_guard<std::mutex> lock(mutex);
            started.push_back(index);
            startedOnWorker = startedOnWorker && std::this_thread::get_id() != caller;
        }
        if (index == 1) std::this_thread::sleep_for(std::chrono::milliseconds(30));
    };
    calcTrialKinematics(model, run.calibration, run.trial, held, {}, options);
    std::sort(started.begin(), started.end());
    EXPECT_EQ(placed, (std::vector<int>{1, 2}));
    EXPECT_EQ(started, (std::vector<int>{1, 2}));
    EXPECT_TRUE(placedOnCaller);
    EXPECT_TRUE(startedOnWorker);
    EXPECT_FALSE(begunBeforePlaced);
    // The known angles (as in the test above), then the one-block result bit for bit.
    for (int f = 0; f < 200; ++f) {
        if (f >= 60 && f <= 70) continue;
        ASSERT_NEAR(held.joints[0].sets[kXyz](f, 2), -run.q[f][2] + 10 * kDeg, kExactAngle_rad)
            << "frame " << f;
    }
    for (size_t s = 0; s < one.joints[0].sets.size(); ++s)
        EXPECT_TRUE(isSameBits(held.joints[0].sets[s].data(), one.joints[0].sets[s].data(), 600))
            << "angle set " << s;
    EXPECT_EQ(held.joints[0].flags, one.joints[0].flags);
}

TEST(Continuity, TheMiddleAngleCrossesGimbalLockThroughTheSecondSolution) {
    const Model model = readInline(kSpinModel);
    std::mt19937_64 rng(32);
    // Cardan XYZ: q2 from 20 to 160 deg in 199 steps (never exactly 90), so
    // the principal q2 turns back at 90 and q1, q3 jump by 180 deg.
    const SpinRun cardan = runSpin(
        model, rng, 200,
        [](double t) { return Vec3(10 + 20 * std::sin(3 * t), 20 + 140 * t, -15 + 10 * t); },
        [](const Vec3& q) { return makeRotation(q, SimTK::XAxis, SimTK::YAxis, SimTK::ZAxis); });
    const auto& xyz = cardan.k.joints[0].sets[kXyz];
    double worst = 0;
    for (int f = 0; f < 200; ++f)
        worst = std::max({worst, std::abs(xyz(f, 0) - cardan.q[f][0]),
                          std::abs(xyz(f, 1) - cardan.q[f][1]),
                          std::abs(xyz(f, 2) - (-cardan.q[f][2] + 10 * kDeg))});
    std::printf(
        "[ spin    ] XYZ q2 through 90 deg: largest step %.2f deg continuous, %.2f deg "
        "raw; worst error %.3g deg\n",
        calcLargestStep(xyz) / kDeg, calcLargestStep(cardan.k.joints[0].sets[kXyzRaw]) / kDeg,
        worst / kDeg);
    // Within 0.35 deg of the lock q1 and q3 are ill-conditioned, by about
    // eps / cos(q2) ~ 4e-14 rad: still far inside the exact tolerance.
    EXPECT_LT(worst, kExactAngle_rad);
    EXPECT_GT(calcLargestStep(cardan.k.joints[0].sets[kXyzRaw]), 170 * kDeg);
    EXPECT_LT(calcLargestStep(xyz), 10 * kDeg);
    EXPECT_GT(xyz(199, 1), 159 * kDeg);

    // Euler ZXZ: q2 from 50 to -50 deg; the principal q2 stays >= 0.
    const SpinRun euler = runSpin(
        model, rng, 200,
        [](double t) { return Vec3(40 + 30 * std::sin(2 * t), 50 - 100 * t, -20 + 15 * t); },
        [](const Vec3& q) { return makeRotation(q, SimTK::ZAxis, SimTK::XAxis, SimTK::ZAxis); });
    const auto& zxz = euler.k.joints[0].sets[kZxz];
    worst = 0;
    for (int f = 0; f < 200; ++f)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(zxz(f, c) - euler.q[f][c]));
    EXPECT_LT(worst, kExactAngle_rad);
    EXPECT_LT(calcLargestStep(zxz), 10 * kDeg);
    EXPECT_GT(calcLargestStep(euler.k.joints[0].sets[kZxzRaw]), 170 * kDeg);
}

TEST(Continuity, TheGimbalFlagMarksExactlyTheFramesWithinTheMargin) {
    const Model model = readInline(kSpinModel);
    std::mt19937_64 rng(33);
    // XYZ q2 sweeps 80..100 deg and ZXZ q2 sweeps -10..10 deg in steps of
    // 20/199 deg; no frame lies within 0.02 deg of the 1 deg margin.
    const SpinRun cardan = runSpin(
        model, rng, 200, [](double t) { return Vec3(5, 80 + 20 * t, -7); },
        [](const Vec3& q) { return makeRotation(q, SimTK::XAxis, SimTK::YAxis, SimTK::ZAxis); });
    const SpinRun euler = runSpin(
        model, rng, 200, [](double t) { return Vec3(5, -10 + 20 * t, -7); },
        [](const Vec3& q) { return makeRotation(q, SimTK::ZAxis, SimTK::XAxis, SimTK::ZAxis); });
    int flaggedCardan = 0, flaggedEuler = 0;
    for (int f = 0; f < 200; ++f) {
        const unsigned char c = cardan.k.joints[0].flags[f], e = euler.k.joints[0].flags[f];
        const bool nearCardan = std::abs(cardan.q[f][1] - 90 * kDeg) < 1 * kDeg;
        const bool nearEuler = std::abs(euler.q[f][1]) < 1 * kDeg;
        for (int set : {kXyz, kXyzRaw})
            EXPECT_EQ((c >> (kJointGimbalBit0 + set)) & 1, nearCardan ? 1 : 0) << f;
        for (int set : {kZxz, kZxzRaw})
            EXPECT_EQ((e >> (kJointGimbalBit0 + set)) & 1, nearEuler ? 1 : 0) << f;
        EXPECT_EQ(c & (JointProximalInvalid | JointDistalInvalid), 0);
        flaggedCardan += nearCardan;
        flaggedEuler += nearEuler;
    }
    EXPECT_EQ(flaggedCardan, 20);  // 2 deg of a 20 deg sweep in 199 steps
    EXPECT_EQ(flaggedEuler, 20);
}

// ---------------------------------------------------------------------------
// Sides: a mirrored right knee is a left knee with the same clinical angles.

// A right leg for knee_right.xml's construction (as tests/kinematics_test.cpp
// builds it): in the thigh Acs the epicondyles lie at (+-w, 0, +-e), the ASIS
// on +z; the shank Acs shares the origin, its z points from the ankle centre
// (on its -z axis) to the origin. The static knee rotation R0 = R_u(a0)
// R_y(b0), u the epicondylar axis, keeps the epicondyles in the shank's x-z
// plane.
class KneeLeg {
  public:
    explicit KneeLeg(std::mt19937_64& rng) : rng_(rng) {
        std::uniform_real_distribution<double> width(0.040, 0.060), tilt(-0.010, 0.010),
            length(0.35, 0.45), angle(-15 * kDeg, 15 * kDeg), x(0.02, 0.09), y(-0.05, 0.05);
        w_ = width(rng);
        e_ = tilt(rng);
        thigh_ = length(rng);
        shank_ = length(rng);
        R0_ = Rotation(angle(rng), SimTK::UnitVec3(Vec3(w_, 0, e_))) *
              Rotation(angle(rng) / 3, SimTK::YAxis);
        X_GcsThigh0_ = makeRandomPose(rng);
        for (int k = 0; k < 3; ++k) {
            thighCluster_.emplace_back(x(rng), y(rng), 0.15 + 0.05 * k);
            shankCluster_.emplace_back(x(rng), y(rng), -0.10 - 0.06 * k);
        }
    }

    const Rotation& getStaticKneeRotation() const { return R0_; }

    MarkerTrial makeStaticTrial() const {
        MarkerTrial t = makeEmptyTrial("static.synthetic", 1);
        const Transform X_S = X_GcsThigh0_ * Transform(R0_);
        addBodyPoint(t, "ASIS", {X_GcsThigh0_}, Vec3(0, 0, thigh_));
        addBodyPoint(t, "LAT_KNEE", {X_GcsThigh0_}, Vec3(w_, 0, e_));
        addBodyPoint(t, "MED_KNEE", {X_GcsThigh0_}, Vec3(-w_, 0, -e_));
        addBodyPoint(t, "LAT_ANKLE", {X_S}, Vec3(0.035, 0.012, -shank_ + 0.004));
        addBodyPoint(t, "MED_ANKLE", {X_S}, Vec3(-0.035, -0.012, -shank_ - 0.004));
        addClusters(t, {X_GcsThigh0_}, {X_S});
        return t;
    }

    MarkerTrial makeDynamicTrial(const std::vector<Transform>& X_GcsThigh,
                                 const std::vector<Transform>& X_ThighShank) const {
        MarkerTrial t = makeEmptyTrial("dynamic.synthetic", static_cast<long>(X_GcsThigh.size()));
        std::vector<Transform> X_GcsShank;
        for (size_t f = 0; f < X_GcsThigh.size(); ++f)
            X_GcsShank.push_back(X_GcsThigh[f] * X_ThighShank[f]);
        addClusters(t, X_GcsThigh, X_GcsShank);
        return t;
    }

  private:
    void addClusters(MarkerTrial& t, const std::vector<Transform>& X_T,
                     const std::vector<Transform>& X_S) const {
        for (int k = 0; k < 3; ++k) {
            addBodyPoint(t, "T" + std::to_string(k + 1), X_T, thighCluster_[k]);
            addBodyPoint(t, "S" + std::to_string(k + 1), X_S, shankCluster_[k]);
        }
    }

    std::mt19937_64& rng_;
    double w_, e_, thigh_, shank_;
    Rotation R0_;
    Transform X_GcsThigh0_;
    std::vector<Vec3> thighCluster_, shankCluster_;
};

/// The mirror image through the lab's sagittal plane: x -> -x.
MarkerTrial mirrorTrial(MarkerTrial t,
                        const std::function<std::string(const std::string&)>& rename = {}) {
    for (Eigen::Matrix3Xd& p : t.positions) p.row(0) *= -1;
    if (rename)
        for (std::string& l : t.labels) l = rename(l);
    return t;
}

TEST(Sides, AMirroredRightKneeGivesTheLeftModelTheRightKneesAngles) {
    const Model right = readModelFile(test::sourcePath("models/knee_right.xml"));
    const Model left = readModelFile(test::sourcePath("models/knee_left.xml"));
    ASSERT_EQ(left.joints[0].side, Side::Left);
    std::mt19937_64 rng(41);
    double worst = 0, worstTruth = 0;
    for (int anatomy = 0; anatomy < 10; ++anatomy) {
        KneeLeg leg(rng);
        const MarkerTrial s = leg.makeStaticTrial();
        const Calibration cr = calcCalibration(right, s);
        const Calibration cl = calcCalibration(left, mirrorTrial(s));
        std::uniform_real_distribution<double> flexion(-10 * kDeg, 120 * kDeg),
            adduction(-15 * kDeg, 15 * kDeg), rotation(-30 * kDeg, 30 * kDeg);
        std::vector<Transform> X_GcsThigh, X_ThighShank;
        std::vector<Vec3> clinical;  // grood_suntay of the right knee, by construction
        for (int f = 0; f < 100; ++f) {
            X_GcsThigh.push_back(makeRandomPose(rng));
            const Vec3 c(flexion(rng), adduction(rng), rotation(rng));
            clinical.push_back(c);
            X_ThighShank.emplace_back(
                makeRotation(Vec3(-c[0], c[1], c[2]), SimTK::XAxis, SimTK::YAxis, SimTK::ZAxis),
                Vec3(0.004, -0.003, 0.002));
        }
        const MarkerTrial d = leg.makeDynamicTrial(X_GcsThigh, X_ThighShank);
        const TrialKinematics kr = calcTrialKinematics(right, cr, d);
        const TrialKinematics kl = calcTrialKinematics(left, cl, mirrorTrial(d));
        for (size_t set = 0; set < 2; ++set) {
            for (int c = 0; c < 3; ++c) {
                worst = std::max(worst, std::abs(cl.staticAngles[0].sets[set](0, c) -
                                                 cr.staticAngles[0].sets[set](0, c)));
                for (int f = 0; f < 100; ++f) {
                    worst = std::max(worst, std::abs(kl.joints[0].sets[set](f, c) -
                                                     kr.joints[0].sets[set](f, c)));
                    if (set == 0)
                        worstTruth = std::max(
                            worstTruth, std::abs(kl.joints[0].sets[0](f, c) - clinical[f][c]));
                }
            }
        }
    }
    std::printf("[ mirror  ] knee_left on mirrored legs vs knee_right: %.3g deg (vs truth %.3g)\n",
                worst / kDeg, worstTruth / kDeg);
    EXPECT_LE(worst, kExactAngle_rad);
    EXPECT_LE(worstTruth, kExactAngle_rad);
}

// ---------------------------------------------------------------------------
// The bilateral model on a body built from known joint angles.

/// Both legs and the pelvis for lower_limb_bilateral.xml, with every Acs known:
/// each segment's markers are placed in its Acs so that the model's
/// construction gives exactly that Acs (see the model's comments). The left
/// leg's coordinates are the right ones with z negated (Z points right on
/// both sides, so lateral is -z on the left).
class BilateralBody {
  public:
    static constexpr int kRight = 0, kLeft = 1;

    /// Per side: hip, knee and ankle joint rotations (distal Acs in proximal
    /// Acs) and the knee's translation beyond the knee centre.
    struct Pose {
        Transform X_GcsPelvis;
        Rotation R_hip[2], R_knee[2], R_ankle[2];
        Vec3 kneeShift[2] = {Vec3(0), Vec3(0)};
    };

    /// Acs poses of one side's segments in one frame.
    struct LegPoses {
        Transform thigh, shank, malleolar, foot;
    };

    double side(int s) const { return s == kRight ? 1 : -1; }
    std::string prefix(int s) const { return s == kRight ? "R" : "L"; }
    Vec3 mirrorZ(const Vec3& p, int s) const { return {p[0], p[1], side(s) * p[2]}; }

    /// Harrington et al. 2007 in the ISB pelvis frame (mm in the paper).
    Vec3 calcHjc(int s) const {
        return {-0.24 * pelvis.PD - 0.0099, -0.30 * pelvis.PW - 0.0109,
                side(s) * (0.33 * pelvis.PW + 0.0073)};
    }

    /// The static knee rotation: R_u(a0) R_x(b0) keeps the epicondylar line u
    /// (in the thigh's Y-Z plane) in the shank's Y-Z plane, as the shank's
    /// construction requires.
    Rotation calcStaticKnee(int s, double a0, double b0) const {
        const SimTK::UnitVec3 u(Vec3(0, epicondyleTilt, side(s) * epicondyleHalfWidth));
        return Rotation(a0, u) * Rotation(b0, SimTK::XAxis);
    }

    /// The malleolar frame in the shank Acs: R_y(tau) R_x(chi) keeps its X
    /// orthogonal to the shank's Y, so the knee centre direction lies in its
    /// Y-Z plane; mirrored on the left.
    Rotation calcMalleolarRotation(int s) const {
        return Rotation(side(s) * torsion, SimTK::YAxis) * Rotation(side(s) * tilt, SimTK::XAxis);
    }

    LegPoses calcLegPoses(const Pose& pose, int s) const {
        LegPoses leg;
        leg.thigh = pose.X_GcsPelvis * Transform(pose.R_hip[s], calcHjc(s));
        leg.shank =
            leg.thigh * Transform(pose.R_knee[s], Vec3(0, -thighLength, 0) + pose.kneeShift[s]);
        leg.malleolar = leg.shank * Transform(calcMalleolarRotation(s), Vec3(0, -shankLength, 0));
        leg.foot = leg.malleolar * Transform(pose.R_ankle[s], Vec3(0));
        return leg;
    }

    MarkerTrial makeTrial(const std::vector<Pose>& poses, bool isStatic,
                          const std::string& name) const {
        MarkerTrial t = makeEmptyTrial(name, static_cast<long>(poses.size()));
        std::vector<Transform> X_GcsPelvis;
        for (const Pose& p : poses) X_GcsPelvis.push_back(p.X_GcsPelvis);
        addPelvis(t, pelvis, X_GcsPelvis);
        for (int s : {kRight, kLeft}) {
            std::vector<Transform> thigh, shank, foot;
            for (const Pose& p : poses) {
                const LegPoses leg = calcLegPoses(p, s);
                thigh.push_back(leg.thigh);
                shank.push_back(leg.shank);
                foot.push_back(leg.foot);
            }
            const std::string P = prefix(s);
            for (int k = 0; k < 4; ++k) {
                addBodyPoint(t, P + "TH" + std::to_string(k + 1), thigh,
                             mirrorZ(thighCluster[k], s));
                addBodyPoint(t, P + "SH" + std::to_string(k + 1), shank,
                             mirrorZ(shankCluster[k], s));
            }
            addBodyPoint(t, P + "HEE", foot, mirrorZ(heel, s));
            addBodyPoint(t, P + "TOE", foot, mirrorZ(heel + Vec3(0.19, 0, 0), s));
            addBodyPoint(t, P + "MT5", foot, mirrorZ(heel + Vec3(0.16, 0, 0.045), s));
            if (!isStatic) continue;
            const double h = epicondyleHalfWidth, e = epicondyleTilt;
            addBodyPoint(t, P + "KNE", thigh, mirrorZ(Vec3(0, -thighLength + e, h), s));
            addBodyPoint(t, P + "KNM", thigh, mirrorZ(Vec3(0, -thighLength - e, -h), s));
            // Lateral malleolus at AJC + (d / 2) Z_m on the right: Z_m is the
            // malleolar frame's z, mirrored with the frame on the left.
            const Vec3 ajc(0, -shankLength, 0);
            const Vec3 half = calcMalleolarRotation(s) * Vec3(0, 0, malleolarWidth / 2);
            addBodyPoint(t, P + "ANK", shank, ajc + side(s) * half);
            addBodyPoint(t, P + "ANM", shank, ajc - side(s) * half);
        }
        return t;
    }

    Pelvis pelvis;
    double thighLength = 0.42, shankLength = 0.40;
    double epicondyleHalfWidth = 0.047, epicondyleTilt = 0.006;
    double malleolarWidth = 0.068, torsion = 22 * kDeg, tilt = 9 * kDeg;
    Vec3 heel{-0.05, -0.06, 0.004};
    Vec3 thighCluster[4] = {Vec3(0.05, -0.12, 0.06), Vec3(0.07, -0.20, 0.075),
                            Vec3(0.03, -0.26, 0.08), Vec3(0.08, -0.30, 0.05)};
    Vec3 shankCluster[4] = {Vec3(0.06, -0.10, 0.05), Vec3(0.05, -0.18, 0.07),
                            Vec3(0.02, -0.24, 0.065), Vec3(0.07, -0.27, 0.03)};
};

/// Clinical angles per side of lower_limb_bilateral.xml from ISB Z-X-Y angles:
/// signs (hip, knee, ankle) on the right (1, 1, 1), (-1, 1, 1), (1, 1, 1);
/// the left negates q2 and q3.
Vec3 toClinical(const Vec3& q, int joint, int side) {
    const double s1 = joint == 1 ? -1 : 1, s = side == BilateralBody::kRight ? 1 : -1;
    return {s1 * q[0], s * q[1], s * q[2]};
}
Vec3 fromClinical(const Vec3& c, int joint, int side) {
    return toClinical(c, joint, side);  // each sign is its own inverse
}
/// Simbody's Z-X-Y angles of R (an independent conversion).
Vec3 calcZxyAngles(const Rotation& R) {
    return R.convertThreeAxesRotationToThreeAngles(SimTK::BodyRotationSequence, SimTK::ZAxis,
                                                   SimTK::XAxis, SimTK::YAxis);
}

int findJoint(const Model& model, const std::string& name) {
    for (size_t j = 0; j < model.joints.size(); ++j)
        if (model.joints[j].name == name) return static_cast<int>(j);
    ADD_FAILURE() << "no joint " << name;
    return 0;
}

const char* const kJointNames[2][3] = {{"right_hip", "right_knee", "right_ankle"},
                                       {"left_hip", "left_knee", "left_ankle"}};

BilateralBody::Pose makeStaticPose(const BilateralBody& body, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> small(-8 * kDeg, 8 * kDeg);
    BilateralBody::Pose p;
    p.X_GcsPelvis = makeRandomPose(rng);
    for (int s : {0, 1}) {
        p.R_hip[s] = makeZxy(Vec3(small(rng), small(rng), small(rng)));
        p.R_knee[s] = body.calcStaticKnee(s, small(rng), small(rng) / 2);
        p.R_ankle[s] = makeZxy(Vec3(small(rng), small(rng), small(rng)));
    }
    return p;
}

TEST(ShippedModels, LowerLimbBilateralRecoversKnownHipKneeAndAnkleAngles) {
    const Model model = readModelFile(test::sourcePath("models/lower_limb_bilateral.xml"));
    EXPECT_EQ(model.segments.size(), 9u);
    EXPECT_EQ(model.joints.size(), 6u);
    const BilateralBody body;
    std::mt19937_64 rng(51);
    const BilateralBody::Pose rest = makeStaticPose(body, rng);
    const Calibration calibration =
        calcCalibration(model, body.makeTrial({rest}, true, "static.synthetic"));
    for (int s : {0, 1}) {
        const Rotation R[3] = {rest.R_hip[s], rest.R_knee[s], rest.R_ankle[s]};
        for (int j = 0; j < 3; ++j) {
            const Vec3 expected = toClinical(calcZxyAngles(R[j]), j, s);
            const auto& got = calibration.staticAngles[findJoint(model, kJointNames[s][j])].sets[0];
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(got(0, c), expected[c], kExactAngle_rad) << kJointNames[s][j];
        }
    }

    // Gait-like ranges, the pelvis anywhere; one thigh marker missing in
    // frame 3 and one shank marker in frame 4 (the clusters fit three).
    std::uniform_real_distribution<double> hipFlexion(-20 * kDeg, 60 * kDeg),
        kneeFlexion(0, 100 * kDeg), dorsiflexion(-30 * kDeg, 25 * kDeg), ab(-15 * kDeg, 15 * kDeg),
        rot(-25 * kDeg, 25 * kDeg), shift(-0.005, 0.005);
    const int frames = 120;
    std::vector<BilateralBody::Pose> poses;
    std::vector<std::array<std::array<Vec3, 3>, 2>> truth(frames);
    for (int f = 0; f < frames; ++f) {
        BilateralBody::Pose p;
        p.X_GcsPelvis = makeRandomPose(rng);
        for (int s : {0, 1}) {
            truth[f][s] = {Vec3(hipFlexion(rng), ab(rng), rot(rng)),
                           Vec3(kneeFlexion(rng), ab(rng), rot(rng)),
                           Vec3(dorsiflexion(rng), ab(rng), rot(rng))};
            p.R_hip[s] = makeZxy(fromClinical(truth[f][s][0], 0, s));
            p.R_knee[s] = makeZxy(fromClinical(truth[f][s][1], 1, s));
            p.R_ankle[s] = makeZxy(fromClinical(truth[f][s][2], 2, s));
            p.kneeShift[s] = Vec3(shift(rng), shift(rng), shift(rng));
        }
        poses.push_back(p);
    }
    MarkerTrial trial = body.makeTrial(poses, false, "walk.synthetic");
    trial.positions[trial.findMarker("RTH2")].col(3).setConstant(kNaN);
    trial.positions[trial.findMarker("LSH4")].col(4).setConstant(kNaN);
    const TrialKinematics k = calcTrialKinematics(model, calibration, trial);
    double worst = 0;
    for (int s : {0, 1})
        for (int j = 0; j < 3; ++j) {
            const JointAngles& a = k.joints[findJoint(model, kJointNames[s][j])];
            for (int f = 0; f < frames; ++f) {
                ASSERT_EQ(a.flags[f], JointOk) << kJointNames[s][j] << " frame " << f;
                for (int c = 0; c < 3; ++c)
                    worst = std::max(worst, std::abs(a.sets[0](f, c) - truth[f][s][j][c]));
            }
        }
    std::printf("[ models  ] lower_limb_bilateral, 6 joints x %d frames: worst error %.3g deg\n",
                frames, worst / kDeg);
    EXPECT_LE(worst, kExactAngle_rad);

    // Hip centres carried by the pelvis, knee centres by the thighs.
    for (const LandmarkTrack& track : k.landmarks) {
        const std::string& name = model.landmarks[track.landmark].name;
        const int s = name[0] == 'R' ? 0 : 1;
        for (int f = 0; f < frames; ++f) {
            const BilateralBody::LegPoses leg = body.calcLegPoses(poses[f], s);
            Vec3 expected;
            if (name.substr(1) == "HJC")
                expected = poses[f].X_GcsPelvis * body.calcHjc(s);
            else if (name.substr(1) == "KJC")
                expected = leg.thigh * Vec3(0, -body.thighLength, 0);
            else
                expected = leg.malleolar.p();  // AJC, carried by the (knee) shank
            const Eigen::Vector3d got = track.p_GcsL.col(f);
            EXPECT_LT(calcPositionError(Vec3(got[0], got[1], got[2]), expected), 1e-11)
                << name << " frame " << f;
        }
    }
    EXPECT_EQ(k.landmarks.size(), 6u);
    const int pelvis = model.findSegment("pelvis");
    for (int f = 0; f < frames; ++f) EXPECT_LT(k.segments[pelvis].fitResidual_m[f], 1e-12);
}

/// Hips and knees of cast_lower_limb.xml on the bilateral body, with one
/// sacral marker at the PSIS midpoint and a fifth marker on each cluster
/// (a fixed weighted sum of the other four, so rigid with them).
MarkerTrial addSacrumAndFifthMarkers(MarkerTrial t) {
    const Eigen::Matrix3Xd sacrum =
        0.5 * (t.positions[t.findMarker("RPSI")] + t.positions[t.findMarker("LPSI")]);
    t.addMarker("SACR", sacrum);
    for (const char* cluster : {"RTH", "RSH", "LTH", "LSH"}) {
        const std::string c(cluster);
        const Eigen::Matrix3Xd fifth =
            0.4 * t.positions[t.findMarker(c + "1")] + 0.3 * t.positions[t.findMarker(c + "2")] +
            0.2 * t.positions[t.findMarker(c + "3")] + 0.1 * t.positions[t.findMarker(c + "4")] +
            0.6 * t.positions[t.findMarker(c + "4")] - 0.6 * t.positions[t.findMarker(c + "1")];
        t.addMarker(c + "5", fifth);
    }
    return t;
}

TEST(ShippedModels, CastLowerLimbRecoversKnownHipAndKneeAnglesWithASacrumOrTwoPsis) {
    const std::string text = test::readTextFile(test::sourcePath("models/cast_lower_limb.xml"));
    // The two edits its header documents: 4-marker clusters, two PSIS.
    std::string fourMarkers = text;
    for (const char* fifth : {" RTH5", " RSH5", " LTH5", " LSH5"})
        fourMarkers = replaceFirst(fourMarkers, fifth, "");
    std::string twoPsis = replaceFirst(
        text,
        R"(<ClusterFitFrame markers="RASI LASI SACR" origin="RASI" axis="LASI" plane="SACR"/>)",
        R"(<ClusterFitFrame markers="RASI LASI RPSI LPSI" origin="RASI" axis="LASI" plane="RPSI"/>)");
    twoPsis = replaceFirst(twoPsis, "<Landmarks>",
                           R"(<Landmarks>
    <Midpoint name="SACR" points="RPSI LPSI"/>)");
    const BilateralBody body;
    std::mt19937_64 rng(61);
    const BilateralBody::Pose rest = makeStaticPose(body, rng);
    std::uniform_real_distribution<double> hipFlexion(-20 * kDeg, 60 * kDeg),
        kneeFlexion(0, 100 * kDeg), ab(-15 * kDeg, 15 * kDeg), rot(-25 * kDeg, 25 * kDeg);
    const int frames = 60;
    std::vector<BilateralBody::Pose> poses;
    std::vector<std::array<std::array<Vec3, 2>, 2>> truth(frames);
    for (int f = 0; f < frames; ++f) {
        BilateralBody::Pose p = rest;
        p.X_GcsPelvis = makeRandomPose(rng);
        for (int s : {0, 1}) {
            truth[f][s] = {Vec3(hipFlexion(rng), ab(rng), rot(rng)),
                           Vec3(kneeFlexion(rng), ab(rng), rot(rng))};
            p.R_hip[s] = makeZxy(fromClinical(truth[f][s][0], 0, s));
            p.R_knee[s] = makeZxy(fromClinical(truth[f][s][1], 1, s));
        }
        poses.push_back(p);
    }
    const MarkerTrial still =
        addSacrumAndFifthMarkers(body.makeTrial({rest}, true, "static.synthetic"));
    MarkerTrial walk = addSacrumAndFifthMarkers(body.makeTrial(poses, false, "walk.synthetic"));
    walk.positions[walk.findMarker("RTH2")].col(3).setConstant(kNaN);
    walk.positions[walk.findMarker("LSH5")].col(4).setConstant(kNaN);
    for (const std::string* variant :
         std::vector<const std::string*>{&text, &fourMarkers, &twoPsis}) {
        const Model model = readModelText(*variant, "cast_lower_limb.xml");
        ASSERT_EQ(model.joints.size(), 4u);
        const Calibration calibration = calcCalibration(model, still);
        const TrialKinematics k = calcTrialKinematics(model, calibration, walk);
        double worst = 0;
        for (int s : {0, 1})
            for (int j = 0; j < 2; ++j) {
                const JointAngles& a = k.joints[findJoint(model, kJointNames[s][j])];
                for (int f = 0; f < frames; ++f) {
                    ASSERT_EQ(a.flags[f], JointOk) << kJointNames[s][j] << " frame " << f;
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst, std::abs(a.sets[0](f, c) - truth[f][s][j][c]));
                }
            }
        std::printf("[ models  ] cast_lower_limb (%s), 4 joints x %d frames: worst %.3g deg\n",
                    variant == &text          ? "sacrum, 5-marker clusters"
                    : variant == &fourMarkers ? "4-marker clusters"
                                              : "two PSIS",
                    frames, worst / kDeg);
        EXPECT_LE(worst, kExactAngle_rad);
    }
}

/// Plug-in Gait's sign table ("lower body angles as output from Plug-in
/// Gait", Vicon): from clinical hip or knee angles of one side to the Y-X-Z
/// Cardan angles. Hip flexion is -q1, knee flexion +q1; the left side
/// negates ab/adduction and rotation.
Vec3 fromPluginGaitClinical(const Vec3& clinical, bool knee, bool right) {
    const double side = right ? 1 : -1;
    return {knee ? clinical[0] : -clinical[0], side * clinical[1], side * clinical[2]};
}

TEST(ShippedModels, PluginGaitLowerBodyReproducesItsAnglesFromItsOwnFrames) {
    const Model model = readModelFile(test::sourcePath("models/plugin_gait_lower_body.xml"));
    EXPECT_EQ(model.findStaticTrialNeed(), "");
    std::mt19937_64 rng(71);
    std::uniform_real_distribution<double> hipFlexion(-20 * kDeg, 60 * kDeg),
        kneeFlexion(0, 100 * kDeg), ab(-15 * kDeg, 15 * kDeg), rot(-25 * kDeg, 25 * kDeg);
    const int frames = 50;
    // Segment poses of Plug-in Gait's frames (X anterior, Y left, Z proximal
    // on both sides), and its O/A/L/P bones at unequal distances.
    std::map<std::string, std::vector<Transform>> X_GcsSegment;
    std::array<std::array<std::vector<Vec3>, 2>, 2> truth;  // [side][hip, knee], per frame
    for (int f = 0; f < frames; ++f) {
        const Transform X_GcsPelvis = makeRandomPose(rng);
        X_GcsSegment["PEL"].push_back(X_GcsPelvis);
        for (bool right : {true, false}) {
            const int s = right ? 0 : 1;
            const Vec3 hip(hipFlexion(rng), ab(rng), rot(rng));
            const Vec3 knee(kneeFlexion(rng), ab(rng), rot(rng));
            truth[s][0].push_back(hip);
            truth[s][1].push_back(knee);
            auto yxz = [](const Vec3& q) {
                return makeRotation(q, SimTK::YAxis, SimTK::XAxis, SimTK::ZAxis);
            };
            const double left = right ? -1 : 1;
            const Transform X_GcsFemur =
                X_GcsPelvis * Transform(yxz(fromPluginGaitClinical(hip, false, right)),
                                        Vec3(-0.02, left * 0.08, -0.07));
            const Transform X_GcsTibia =
                X_GcsFemur *
                Transform(yxz(fromPluginGaitClinical(knee, true, right)), Vec3(0, 0, -0.42));
            X_GcsSegment[std::string(right ? "R" : "L") + "FE"].push_back(X_GcsFemur);
            X_GcsSegment[std::string(right ? "R" : "L") + "TI"].push_back(X_GcsTibia);
        }
    }
    MarkerTrial exact = makeEmptyTrial("pig.synthetic", frames);
    for (const auto& [prefix, poses] : X_GcsSegment) {
        addBodyPoint(exact, prefix + "O", poses, Vec3(0));
        addBodyPoint(exact, prefix + "A", poses, Vec3(0.13, 0, 0));
        addBodyPoint(exact, prefix + "L", poses, Vec3(0, 0.09, 0));
        addBodyPoint(exact, prefix + "P", poses, Vec3(0, 0, 0.16));
    }
    // As a C3D file holds them: 32-bit floats in mm.
    MarkerTrial stored = exact;
    for (Eigen::Matrix3Xd& p : stored.positions) p = (p * 1000).cast<float>().cast<double>() / 1000;
    const Calibration none = makeCalibrationWithoutStatic(model);
    for (const MarkerTrial* trial : {&exact, &stored}) {
        const TrialKinematics k = calcTrialKinematics(model, none, *trial);
        double worst = 0;
        for (int s : {0, 1})
            for (int j = 0; j < 2; ++j) {
                const JointAngles& a = k.joints[findJoint(model, kJointNames[s][j])];
                for (int f = 0; f < frames; ++f) {
                    ASSERT_EQ(a.flags[f], JointOk) << kJointNames[s][j] << " frame " << f;
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst, std::abs(a.sets[0](f, c) - truth[s][j][f][c]));
                }
            }
        std::printf(
            "[ models  ] plugin_gait_lower_body (%s), 4 joints x %d frames: worst %.3g "
            "deg\n",
            trial == &exact ? "exact" : "float32 mm", frames, worst / kDeg);
        // float32 mm: about 6e-5 mm at a metre over 90 mm arms, ~4e-5 deg.
        EXPECT_LE(worst, trial == &exact ? kExactAngle_rad : 2e-4 * kDeg);
    }
}

TEST(ShippedModels, PluginGaitLowerBodyMatchesViconsOwnAnglesOnARealTrial) {
    // A Vicon trial (tests/data/vicon/SOURCE.md) holding Plug-in Gait's
    // segment points (markers of the trial) and its own angles, stored as
    // POINT:ANGLES points in degrees, which the trial leaves out: those are
    // read from the file as it stands.
    const std::string path = test::dataPath("vicon/FunctionalStatic.c3d");
    const MarkerTrial trial = readTrial(path, {});
    const C3dFile file = readC3dFile(path);
    const Model model = readModelFile(test::sourcePath("models/plugin_gait_lower_body.xml"));
    const TrialKinematics k =
        calcTrialKinematics(model, makeCalibrationWithoutStatic(model), trial);
    const std::map<std::string, std::string> vicon = {{"right_hip", "RHipAngles"},
                                                      {"left_hip", "LHipAngles"},
                                                      {"right_knee", "RKneeAngles"},
                                                      {"left_knee", "LKneeAngles"}};
    for (const auto& [joint, label] : vicon) {
        const auto found = std::find(file.labels.begin(), file.labels.end(), label);
        ASSERT_NE(found, file.labels.end()) << label;
        const auto m = static_cast<std::size_t>(found - file.labels.begin());
        ASSERT_EQ(file.pointTypes[m], "ANGLES") << label;
        const JointAngles& a = k.joints[findJoint(model, joint)];
        double worst = 0;
        for (long f = 0; f < trial.frameCount(); ++f) {
            ASSERT_TRUE(a.isValid(f)) << joint << " frame " << f;
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(a.sets[0](f, c) / kDeg - file.points[m](c, f)));
        }
        std::printf(
            "[ models  ] plugin_gait_lower_body vs Vicon's %s, %ld frames: worst %.3g deg\n",
            label.c_str(), trial.frameCount(), worst);
        // Vicon's points and angles are 32-bit floats: 2.5e-5 deg measured.
        EXPECT_LT(worst, 1e-4) << joint;
    }
}

TEST(Sides, AMirroredBodyGivesTheLeftJointsTheRightJointsAngles) {
    const Model model = readModelFile(test::sourcePath("models/lower_limb_bilateral.xml"));
    BilateralBody body;
    body.pelvis.s = 0.045;
    std::mt19937_64 rng(52);
    const BilateralBody::Pose rest = makeStaticPose(body, rng);
    std::vector<BilateralBody::Pose> poses;
    std::uniform_real_distribution<double> any(-40 * kDeg, 40 * kDeg);
    for (int f = 0; f < 80; ++f) {
        BilateralBody::Pose p;
        p.X_GcsPelvis = makeRandomPose(rng);
        for (int s : {0, 1}) {
            p.R_hip[s] = makeZxy(Vec3(any(rng), any(rng), any(rng)));
            p.R_knee[s] = makeZxy(Vec3(any(rng), any(rng) / 3, any(rng)));
            p.R_ankle[s] = makeZxy(Vec3(any(rng), any(rng), any(rng)));
        }
        poses.push_back(p);
    }
    const MarkerTrial s0 = body.makeTrial({rest}, true, "static.synthetic");
    const MarkerTrial d0 = body.makeTrial(poses, false, "dynamic.synthetic");
    auto swapSides = [](const std::string& label) {
        return (label[0] == 'R' ? "L" : "R") + label.substr(1);
    };
    const Calibration c0 = calcCalibration(model, s0);
    const Calibration c1 = calcCalibration(model, mirrorTrial(s0, swapSides));
    const TrialKinematics k0 = calcTrialKinematics(model, c0, d0);
    const TrialKinematics k1 = calcTrialKinematics(model, c1, mirrorTrial(d0, swapSides));
    double worst = 0;
    for (int s : {0, 1})
        for (int j = 0; j < 3; ++j) {
            const int original = findJoint(model, kJointNames[s][j]);
            const int mirrored = findJoint(model, kJointNames[1 - s][j]);
            for (int c = 0; c < 3; ++c) {
                worst = std::max(worst, std::abs(c0.staticAngles[original].sets[0](0, c) -
                                                 c1.staticAngles[mirrored].sets[0](0, c)));
                for (int f = 0; f < 80; ++f)
                    worst = std::max(worst, std::abs(k0.joints[original].sets[0](f, c) -
                                                     k1.joints[mirrored].sets[0](f, c)));
            }
        }
    std::printf("[ mirror  ] lower_limb_bilateral, mirrored body, left vs right: %.3g deg\n",
                worst / kDeg);
    EXPECT_LE(worst, kExactAngle_rad);
}

TEST(ShippedModels, EveryModelFileParsesAndNamesItsConventions) {
    for (const char* file :
         {"models/knee_right.xml", "models/knee_left.xml", "models/lower_limb_bilateral.xml"}) {
        const std::string text = test::readTextFile(test::sourcePath(file));
        const Model model = readModelText(text, file);
        EXPECT_FALSE(model.description.empty()) << file;
        // Each model documents its sources in its comments.
        EXPECT_TRUE(contains(text, "Grood")) << file;
        EXPECT_TRUE(contains(text, "Wu et al. 2002")) << file;
        for (const JointDef& j : model.joints) EXPECT_NE(j.side, Side::None) << file;
    }
}

// ---------------------------------------------------------------------------
// Static-trial problems of the new elements name their item.

TEST(ModelLanguageCalibration, ANaNClusterMarkerInTheStaticTrialNamesSegmentAndMarker) {
    const Model model = readInline(kLandmarkModel);
    std::mt19937_64 rng(61);
    const Transform X = makeRandomPose(rng);
    MarkerTrial s = makeLandmarkTrial({X}, {X * Transform(Rotation(0.3, SimTK::XAxis))}, true);
    s.positions[s.findMarker("B4")].setConstant(kNaN);
    try {
        calcCalibration(model, s);
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_TRUE(contains(what, "static.synthetic")) << what;
        EXPECT_TRUE(contains(what, "segment 'b'"));
        EXPECT_TRUE(contains(what, "B4"));
        EXPECT_TRUE(contains(what, "ClusterFitFrame"));
    }
}

TEST(ModelLanguageCalibration, ACollapsedPelvisNamesTheHipCentre) {
    // The pointers P1, P2 stand in for the PSIS and are moved onto the line
    // through the "ASIS" A1, A2: their midpoint is the ASIS midpoint.
    const Model model = readInline(
        replaceFirst(kLandmarkModel, "<Midpoint name=\"STATIC_ONLY\"",
                     "<HipJointCentre name=\"H\" method=\"bell\" side=\"left\" asis_right=\"A1\" "
                     "asis_left=\"A2\" psis_right=\"P1\" psis_left=\"P2\"/>\n    <Midpoint "
                     "name=\"STATIC_ONLY\""));
    std::mt19937_64 rng(62);
    const Transform X = makeRandomPose(rng);
    MarkerTrial s = makeLandmarkTrial({X}, {X}, true);
    const Eigen::Vector3d a1 = s.positions[s.findMarker("A1")].col(0);
    const Eigen::Vector3d a2 = s.positions[s.findMarker("A2")].col(0);
    s.positions[s.findMarker("P1")].col(0) = 1.5 * a1 - 0.5 * a2;
    s.positions[s.findMarker("P2")].col(0) = 1.5 * a2 - 0.5 * a1;
    try {
        calcCalibration(model, s);
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_TRUE(contains(what, "landmark 'H'")) << what;
        EXPECT_TRUE(contains(what, std::string(kInlineFile) + ":"));
        EXPECT_TRUE(contains(what, "static.synthetic"));
        EXPECT_TRUE(contains(what, "pelvis frame"));
    }
}

// ---------------------------------------------------------------------------
// Document errors of the new elements: file, line and item.

std::string readModelError(const std::string& text) {
    try {
        readInline(text);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "the document parsed without an error";
    return "";
}

/// Replaces `from` by `to` in the landmark model, expects an error at the line
/// of `to` naming `item` and `what`.
void expectDocumentError(const std::string& from, const std::string& to, const std::string& item,
                         const std::string& what, const std::string& lineOf = "") {
    const std::string text = replaceFirst(kLandmarkModel, from, to);
    const std::string message = readModelError(text);
    const int line = findLine(text, lineOf.empty() ? to : lineOf);
    EXPECT_TRUE(contains(message, std::string(kInlineFile) + ":" + std::to_string(line) + ":"));
    EXPECT_TRUE(contains(message, item));
    EXPECT_TRUE(contains(message, what));
}

TEST(ModelLanguageError, WeightsDoNotMatchThePoints) {
    expectDocumentError("weights=\"0.2 0.5 0.3\"", "weights=\"0.5 0.5\"", "<WeightedPoint weights",
                        "2 weights for 3 points");
}

TEST(ModelLanguageError, WeightsDoNotSumToOne) {
    expectDocumentError("weights=\"0.2 0.5 0.3\"", "weights=\"0.2 0.5 0.4\"",
                        "<WeightedPoint weights", "sum to 1.1");
}

TEST(ModelLanguageError, WeightsAreNotNumbers) {
    expectDocumentError("weights=\"0.2 0.5 0.3\"", "weights=\"0.2 half 0.3\"",
                        "<WeightedPoint weights", "not a list of numbers");
}

TEST(ModelLanguageError, OffsetIsNotThreeNumbers) {
    expectDocumentError("offset_m=\"0.01 0.02 -0.03\"", "offset_m=\"0.01 0.02\"",
                        "<OffsetPoint offset_m", "not three numbers");
}

TEST(ModelLanguageError, LandmarkCarriedByAnUnknownSegment) {
    expectDocumentError("points=\"P1 P2\" segment=\"a\"", "points=\"P1 P2\" segment=\"thigh\"",
                        "<Midpoint segment", "no segment 'thigh'");
}

TEST(ModelLanguageError, OffsetPointInAFrameThatNeedsItself) {
    // b's Acs has its origin at V; OB may use it, but V may not use b's Acs.
    expectDocumentError("<Midpoint name=\"V\" points=\"P1 P2\" segment=\"a\"/>",
                        "<Midpoint name=\"V0\" points=\"P1 P2\"/>\n    <OffsetPoint name=\"V\" "
                        "segment=\"b\" frame=\"anatomical\" from=\"V0\" offset_m=\"0 0 0\"/>",
                        "<OffsetPoint frame", "uses landmark 'V'", "<OffsetPoint name=\"V\"");
}

TEST(ModelLanguageError, OffsetPointFromALaterLandmark) {
    expectDocumentError("from=\"A2\"", "from=\"V\"", "<OffsetPoint from", "declared below it");
}

TEST(ModelLanguageError, HipJointCentreUsesOnePointTwice) {
    const std::string hjc =
        "<HipJointCentre name=\"H\" method=\"harrington\" side=\"right\" "
        "asis_right=\"A1\" asis_left=\"A2\" psis_right=\"A3\" psis_left=\"A3\"/>";
    expectDocumentError(
        "<Midpoint name=\"STATIC_ONLY\"", hjc + "\n    <Midpoint name=\"STATIC_ONLY\"",
        "<HipJointCentre psis_left=...>", "uses one point, 'A3', as psis_right and psis_left", hjc);
}

TEST(ModelLanguageError, HipJointCentreWithAnUnknownMethod) {
    const std::string hjc =
        "<HipJointCentre name=\"H\" method=\"davis\" side=\"right\" "
        "asis_right=\"A1\" asis_left=\"A2\" psis_right=\"A3\" psis_left=\"A4\"/>";
    expectDocumentError("<Midpoint name=\"STATIC_ONLY\"",
                        hjc + "\n    <Midpoint name=\"STATIC_ONLY\"", "<HipJointCentre method",
                        "'davis' is not one of: bell, harrington", hjc);
}

TEST(ModelLanguageError, ClusterOriginIsNotAClusterMarker) {
    expectDocumentError("origin=\"B1\" axis=\"B2\" plane=\"B3\" min_markers",
                        "origin=\"B5\" axis=\"B2\" plane=\"B3\" min_markers",
                        "<ClusterFitFrame origin", "'B5' is not one of the cluster's markers");
}

TEST(ModelLanguageError, ClusterOfTwoMarkers) {
    expectDocumentError("markers=\"B1 B2 B3 B4\"", "markers=\"B1 B2\"", "<ClusterFitFrame markers",
                        "at least three markers, found 2");
}

TEST(ModelLanguageError, ClusterNeedsMoreMarkersThanItHas) {
    expectDocumentError("min_markers=\"3\"", "min_markers=\"5\"", "<ClusterFitFrame min_markers",
                        "exceeds the cluster's 4 markers");
}

TEST(ModelLanguageError, ClusterMarkerListedTwice) {
    expectDocumentError("markers=\"B1 B2 B3 B4\"", "markers=\"B1 B2 B3 B2\"", "<ClusterFitFrame>",
                        "marker 'B2' is used twice in one cluster");
}

TEST(ModelLanguageError, CrossAxisOfOneLine) {
    expectDocumentError("second_from=\"B1\" second_to=\"B3\"/>\n      <SecondaryAxis",
                        "second_from=\"B2\" second_to=\"B1\"/>\n      <SecondaryAxis",
                        "<PrimaryCrossAxis>", "cross product is zero", "<PrimaryCrossAxis");
}

TEST(ModelLanguageError, CrossAxisWithoutItsSecondDirection) {
    expectDocumentError("second_from=\"B1\" second_to=\"B5\"", "second_from=\"B1\"",
                        "<SecondaryCrossAxis>", "required attribute 'second_to' is missing",
                        "<SecondaryCrossAxis");
}

TEST(ModelLanguageError, TwoPrimaryAxes) {
    expectDocumentError("<SecondaryAxis axis=\"x\" from=\"B1\" to=\"B4\"/>",
                        "<PrimaryAxis axis=\"x\" from=\"B1\" to=\"B4\"/>", "<AnatomicalFrame>",
                        "takes at most 1 <PrimaryAxis>, found 2", "<AnatomicalFrame origin=\"V\"");
}

TEST(ModelLanguageError, ContinuousIsNotABoolean) {
    expectDocumentError("continuous=\"false\"", "continuous=\"yes\"", "<AngleSet continuous",
                        "'yes' is not one of: true, false");
}

TEST(ModelLanguageError, AllProblemsOfTheNewElementsAreReportedTogether) {
    std::string text = replaceFirst(kLandmarkModel, "weights=\"0.2 0.5 0.3\"", "weights=\"1 1 1\"");
    text = replaceFirst(text, "offset_m=\"0.05 -0.04 0.02\"", "offset_m=\"x\"");
    text = replaceFirst(text, "min_markers=\"3\"", "min_markers=\"9\"");
    const std::string message = readModelError(text);
    EXPECT_TRUE(contains(message, "3 problems")) << message;
    for (const char* piece : {"weights=\"1 1 1\"", "offset_m=\"x\"", "min_markers=\"9\""})
        EXPECT_TRUE(contains(
            message, std::string(kInlineFile) + ":" + std::to_string(findLine(text, piece)) + ":"));
}

// ---------------------------------------------------------------------------
// The registry documents every new type (jointkin print-xml prints them).

TEST(ModelLanguageRegistry, EveryNewTypeIsRegisteredWithADocLinePerProperty) {
    const Registry& registry = Registry::get();
    const std::map<std::string, std::string> types = {
        {"WeightedPoint", "Landmark"},       {"OffsetPoint", "Landmark"},
        {"HipJointCentre", "Landmark"},      {"ClusterFitFrame", "TechnicalFrameRule"},
        {"PrimaryCrossAxis", "PrimaryAxis"}, {"SecondaryCrossAxis", "SecondaryAxis"},
        {"PrimaryAxis", "PrimaryAxis"},      {"SecondaryAxis", "SecondaryAxis"}};
    for (const auto& [name, category] : types) {
        const TypeInfo* type = registry.find(name);
        ASSERT_NE(type, nullptr) << name;
        EXPECT_EQ(type->category, category);
        EXPECT_FALSE(type->doc.empty()) << name;
        for (const PropertyInfo& p : type->properties)
            EXPECT_FALSE(p.doc.empty()) << name << "." << p.name;
        const std::string xml = printTemplate(*type, registry);
        EXPECT_TRUE(contains(xml, "<" + name + " ")) << xml;
    }
    EXPECT_TRUE(registry.find("ClusterFitFrame")->makeFrameRule);
    EXPECT_NE(registry.find("AngleSet")->findProperty("continuous"), nullptr);
    for (const char* landmark : {"Midpoint", "WeightedPoint", "HipJointCentre"})
        EXPECT_NE(registry.find(landmark)->findProperty("segment"), nullptr) << landmark;
    // The anatomical frame's template still shows a complete frame.
    const std::string frame = printTemplate(*registry.find("AnatomicalFrame"), registry);
    EXPECT_TRUE(contains(frame, "<PrimaryAxis "));
    EXPECT_TRUE(contains(frame, "<SecondaryAxis "));
}

TEST(ModelLanguageRegistry, TheModelReaderBuildsEachNewConstruct) {
    const Model model = readInline(kLandmarkModel);
    ASSERT_EQ(model.landmarks.size(), 6u);
    const LandmarkDef& w = model.landmarks[0];
    EXPECT_EQ(w.kind, LandmarkDef::Kind::WeightedPoint);
    EXPECT_EQ(w.weights, (std::vector<double>{0.2, 0.5, 0.3}));
    EXPECT_EQ(w.segment, 0);
    const LandmarkDef& ot = model.landmarks[1];
    EXPECT_EQ(ot.kind, LandmarkDef::Kind::OffsetPoint);
    EXPECT_EQ(ot.frame, LandmarkDef::Frame::Technical);
    EXPECT_EQ(ot.points, (std::vector<std::string>{"A2"}));
    EXPECT_EQ(ot.offset_m, Vec3(0.01, 0.02, -0.03));
    EXPECT_TRUE(model.landmarks[2].points.empty());  // from the frame's origin
    EXPECT_EQ(model.landmarks[2].frame, LandmarkDef::Frame::Anatomical);
    EXPECT_EQ(model.landmarks[5].segment, -1);
    const auto* fit = dynamic_cast<const ClusterFitFrameRule*>(model.segments[1].technical.get());
    ASSERT_NE(fit, nullptr);
    EXPECT_EQ(fit->getReferenceMarkers(), (std::array<int, 3>{0, 1, 2}));
    EXPECT_EQ(fit->getMinMarkers(), 3);
    EXPECT_TRUE(model.segments[1].anatomical.primary.isCross());
    EXPECT_EQ(model.segments[1].anatomical.primary.to2, "B3");
    EXPECT_FALSE(model.segments[1].anatomical.secondary.isCross());
    EXPECT_TRUE(model.segments[2].anatomical.secondary.isCross());
    EXPECT_FALSE(model.joints[0].angleSets[0].continuous);
    // Static markers: the pointers and B5 (only in a cross axis) are needed,
    // the landmarks are not markers.
    const std::vector<std::string> names = model.listStaticMarkers();
    for (const char* m : {"P1", "P2", "B5", "A4"})
        EXPECT_NE(std::find(names.begin(), names.end(), m), names.end()) << m;
    for (const char* l : {"V", "W", "OT"})
        EXPECT_EQ(std::find(names.begin(), names.end(), l), names.end()) << l;
    EXPECT_EQ(model.listDynamicMarkers(),
              (std::vector<std::string>{"A1", "A2", "A3", "B1", "B2", "B3", "B4"}));
}

}  // namespace
}  // namespace jointkin
