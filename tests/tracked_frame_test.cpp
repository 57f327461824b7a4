// TrackedAnatomicalFrame: an anatomical frame built from markers (or
// Midpoint landmarks of them) in every frame, with no calibration, and a
// model of such frames run without a static trial. Ground truth by
// construction: markers placed along known segment axes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "jointkin/kinematics.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_io.h"
#include "support/h5_reader.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;
const double kDeg = SimTK::Pi / 180;

// Thigh from O/A/L/P markers (origin, anterior x, lateral y, proximal z);
// shank from its origin as the midpoint of two epicondyle markers.
const char* const kTrackedModel = R"(<?xml version="1.0"?>
<JointkinModel name="tracked">
  <Landmarks>
    <Midpoint name="KJC" points="LEP MEP"/>
  </Landmarks>
  <Segment name="thigh">
    <TrackedAnatomicalFrame origin="TO">
      <PrimaryAxis axis="z" from="TO" to="TP"/>
      <SecondaryAxis axis="x" from="TO" to="TA"/>
    </TrackedAnatomicalFrame>
  </Segment>
  <Segment name="shank">
    <TrackedAnatomicalFrame origin="KJC">
      <PrimaryAxis axis="z" from="KJC" to="SP"/>
      <SecondaryAxis axis="y" from="MEP" to="LEP"/>
    </TrackedAnatomicalFrame>
  </Segment>
  <Joint name="knee" proximal="thigh" distal="shank" side="none">
    <AngleSet name="xyz" sequence="XYZ">
      <Angle rotation="1" name="q1" sign="1"/>
      <Angle rotation="2" name="q2" sign="1"/>
      <Angle rotation="3" name="q3" sign="1"/>
    </AngleSet>
  </Joint>
</JointkinModel>
)";

struct Motion {
    MarkerTrial trial;
    std::vector<Vec3> q;  // the shank's XYZ angles in the thigh, per frame
};

void addPoint(MarkerTrial& t, const std::string& name, const std::vector<Vec3>& p) {
    Eigen::Matrix3Xd m(3, static_cast<long>(p.size()));
    for (size_t f = 0; f < p.size(); ++f) m.col(static_cast<long>(f)) << p[f][0], p[f][1], p[f][2];
    t.addMarker(name, m);
}

Motion makeMotion(long frames, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> angle(-50 * kDeg, 50 * kDeg);
    Motion m;
    m.trial.sourceFile = "tracked.synthetic";
    std::vector<Vec3> to, ta, tp, lep, mep, sp;
    for (long f = 0; f < frames; ++f) {
        m.trial.time_s.push_back(0.01 * static_cast<double>(f));
        const Transform X_GcsThigh(test::makeRandomRotation(rng),
                                   Vec3(0.1 * static_cast<double>(f), 0.5, 0.9));
        const Vec3 q(angle(rng), angle(rng), angle(rng));
        const Rotation R_ThighShank = Rotation(q[0], SimTK::XAxis) * Rotation(q[1], SimTK::YAxis) *
                                      Rotation(q[2], SimTK::ZAxis);
        const Transform X_GcsShank = X_GcsThigh * Transform(R_ThighShank, Vec3(0.01, 0, -0.4));
        to.push_back(X_GcsThigh.p());
        ta.push_back(X_GcsThigh * Vec3(0.1, 0, 0));
        tp.push_back(X_GcsThigh * Vec3(0, 0, 0.1));
        lep.push_back(X_GcsShank * Vec3(0, 0.05, 0));
        mep.push_back(X_GcsShank * Vec3(0, -0.05, 0));
        sp.push_back(X_GcsShank * Vec3(0, 0, 0.08));
        m.q.push_back(q);
    }
    addPoint(m.trial, "TO", to);
    addPoint(m.trial, "TA", ta);
    addPoint(m.trial, "TP", tp);
    addPoint(m.trial, "LEP", lep);
    addPoint(m.trial, "MEP", mep);
    addPoint(m.trial, "SP", sp);
    return m;
}

TEST(TrackedFrame, AnglesFromFramesTrackedEveryFrameNeedNoStaticTrial) {
    const Model model = readModelText(kTrackedModel, "tracked.xml");
    EXPECT_EQ(model.findStaticTrialNeed(), "");
    Motion m = makeMotion(40, 3);
    m.trial.positions[m.trial.findMarker("MEP")].col(7).setConstant(test::kNaN);
    m.trial.positions[m.trial.findMarker("TA")].col(9) =
        m.trial.positions[m.trial.findMarker("TO")].col(9) +
        0.1 * (m.trial.positions[m.trial.findMarker("TP")].col(9) -
               m.trial.positions[m.trial.findMarker("TO")].col(9));  // x along z: degenerate
    const Calibration calibration = makeCalibrationWithoutStatic(model);
    const TrialKinematics k = calcTrialKinematics(model, calibration, m.trial);
    for (long f = 0; f < 40; ++f) {
        if (f == 7 || f == 9) continue;
        ASSERT_TRUE(k.joints[0].isValid(f)) << f;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(k.joints[0].sets[0](f, c), m.q[f][c], test::tol::kExactAngle_rad)
                << "frame " << f << " angle " << c;
    }
    EXPECT_EQ(k.segments[1].flags[7], FrameMissingMarker);
    EXPECT_EQ(k.segments[0].flags[9], FrameDegenerate);
    EXPECT_FALSE(k.joints[0].isValid(7));
    EXPECT_FALSE(k.joints[0].isValid(9));
    // Without a static trial there is no static posture.
    EXPECT_FALSE(calibration.staticAngles[0].isValid(0));
    EXPECT_TRUE(std::isnan(calibration.segments[0].X_GcsAcs.p()[0]));
    EXPECT_EQ(calibration.segments[0].X_LcsAcs.toMat44(), Transform().toMat44());
}

TEST(TrackedFrame, AStaticTrialChangesNothingOfATrackedFrame) {
    const Model model = readModelText(kTrackedModel, "tracked.xml");
    const Motion still = makeMotion(1, 5);
    const Motion m = makeMotion(20, 6);
    const Calibration calibrated = calcCalibration(model, still.trial);
    EXPECT_EQ(calibrated.segments[1].X_LcsAcs.toMat44(), Transform().toMat44());
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(calibrated.staticAngles[0].sets[0](0, c), still.q[0][c],
                    test::tol::kExactAngle_rad);
    const TrialKinematics a = calcTrialKinematics(model, calibrated, m.trial);
    const TrialKinematics b =
        calcTrialKinematics(model, makeCalibrationWithoutStatic(model), m.trial);
    for (long f = 0; f < 20; ++f)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(a.joints[0].sets[0](f, c), b.joints[0].sets[0](f, c));
}

TEST(TrackedFrame, AFrameThatCannotBeBuiltEachFrameIsRefused) {
    // A hip centre is a regression of the static trial, not a sum of markers.
    std::string text =
        test::replaceFirst(kTrackedModel, R"(<Midpoint name="KJC" points="LEP MEP"/>)",
                           R"(<Midpoint name="KJC" points="LEP MEP"/>
    <HipJointCentre name="HJC" method="bell" side="right" asis_right="TO" asis_left="TA" sacrum="SP"/>)");
    text = test::replaceFirst(text, R"(to="TP")", R"(to="HJC")");
    test::expectError([&] { readModelText(text, "bad.xml"); },
                      {"bad.xml:8", "point 'HJC' cannot be built in every frame"});
    const std::string both = test::replaceFirst(
        kTrackedModel, R"(<Segment name="thigh">)",
        R"(<Segment name="thigh"><TechnicalFrame><ThreeMarkerFrame origin="TO" x_axis="TA" xz_plane="TP"/></TechnicalFrame>)");
    test::expectError([&] { readModelText(both, "bad.xml"); },
                      {"bad.xml:6",
                       "needs a TechnicalFrame and an AnatomicalFrame, or a "
                       "TrackedAnatomicalFrame alone"});
}

TEST(TrackedFrame, TheCommandLineRunsATrackedModelWithoutAStaticTrial) {
    const std::string dir = test::makeTestDir();
    test::writeTextFile(dir + "/tracked.xml", kTrackedModel);
    const Motion m = makeMotion(30, 8);
    writeTrialCsv(m.trial, dir + "/walk.csv");
    const test::CliResult r =
        test::runCli({"run", "--model", dir + "/tracked.xml", "--trial", dir + "/walk.csv",
                      "--units", "mm", "--out", dir + "/out.h5"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("no static trial"), std::string::npos) << r.out;
    const test::H5Id file = test::openFile(dir + "/out.h5");
    const std::string subject = "/subjects/subject01";
    EXPECT_EQ(test::readStringAttribute(file.get(), subject, "static_file"), "");
    const std::vector<double> X_LcsAcs =
        test::readDoubles(file.get(), subject + "/calibration/thigh/X_LcsAcs");
    for (int k = 0; k < 16; ++k) EXPECT_EQ(X_LcsAcs[k], k % 5 == 0 ? 1.0 : 0.0) << k;
    const std::vector<double> X_GcsAcs =
        test::readDoubles(file.get(), subject + "/calibration/thigh/X_GcsAcs");
    EXPECT_TRUE(std::isnan(X_GcsAcs[0]));
    const std::vector<double> angles =
        test::readDoubles(file.get(), subject + "/trials/walk/joints/knee/xyz");
    ASSERT_EQ(angles.size(), 90u);
    for (long f = 0; f < 30; ++f)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(angles[3 * f + c], m.q[f][c] / kDeg, 1e-6) << f;  // CSV keeps 17 digits

    // A model calibrated on a static trial still asks for one.
    const test::CliResult calibrated =
        test::runCli({"run", "--model", test::sourcePath("models/knee_right.xml"), "--trial",
                      dir + "/walk.csv", "--units", "mm", "--out", dir + "/knee.h5"});
    EXPECT_NE(calibrated.exitCode, 0);
    EXPECT_NE(calibrated.err.find("--static is required: the model needs a static trial "
                                  "(segment 'thigh' is calibrated on it"),
              std::string::npos)
        << calibrated.err;
}

TEST(TrackedFrame, ASetupSubjectWithoutStaticRunsOnlyForATrackedModel) {
    const std::string dir = test::makeTestDir();
    test::writeTextFile(dir + "/tracked.xml", kTrackedModel);
    writeTrialCsv(makeMotion(10, 9).trial, dir + "/walk.csv");
    const std::string setup = R"(<?xml version="1.0"?>
<JointkinSetup format_version="1">
  <JointkinModel file="MODEL"/>
  <Input units="mm"/>
  <Output path="out.h5"/>
  <Subject id="s01">
    <Trial path="walk.csv"/>
  </Subject>
</JointkinSetup>
)";
    test::writeTextFile(dir + "/setup.xml", test::replaceFirst(setup, "MODEL", "tracked.xml"));
    const test::CliResult r = test::runCli({"run", dir + "/setup.xml", "--quiet"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    test::writeTextFile(dir + "/knee.xml",
                        test::readTextFile(test::sourcePath("models/knee_right.xml")));
    test::writeTextFile(dir + "/setup2.xml", test::replaceFirst(setup, "MODEL", "knee.xml"));
    const test::CliResult bad = test::runCli({"run", dir + "/setup2.xml", "--quiet"});
    EXPECT_NE(bad.exitCode, 0);
    EXPECT_NE(bad.err.find("setup2.xml:6"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("subject 's01' has no <Static> trial, and its model needs one"),
              std::string::npos)
        << bad.err;
}

}  // namespace
}  // namespace jointkin
