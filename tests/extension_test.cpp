// Extension libraries: the test extension loads, is listed by jointkin info,
// and its frame rule and angle convention work from XML; libraries built for
// another version, or whose registration throws, are refused with a message.
#include "jointkin/extension.h"

#include <gtest/gtest.h>

#include <cmath>

#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

const std::string kOk = JOINTKIN_TEST_EXTENSION_ok;
const std::string kWrongVersion = JOINTKIN_TEST_EXTENSION_wrong_version;
const std::string kThrows = JOINTKIN_TEST_EXTENSION_throws;

// knee_right.xml with the thigh on the extension's CentroidFrame and a third
// angle set in the extension's RotationVectorAngles.
std::string makeExtendedModel() {
    std::string text = test::readTextFile(test::sourcePath("models/knee_right.xml"));
    const std::string rule =
        "<ThreeMarkerFrame origin=\"T2\" x_axis=\"T1\" xz_plane=\"T3\" min_angle_deg=\"1\"/>";
    text.replace(text.find(rule), rule.size(), "<CentroidFrame a=\"T2\" b=\"T1\" c=\"T3\"/>");
    const std::string end = "  </Joint>";
    text.insert(text.find(end),
                "    <RotationVectorAngles name=\"rotation_vector\">\n"
                "      <Angle rotation=\"1\" name=\"rx\" sign=\"1\"/>\n"
                "      <Angle rotation=\"2\" name=\"ry\" sign=\"1\"/>\n"
                "      <Angle rotation=\"3\" name=\"rz\" sign=\"1\"/>\n"
                "    </RotationVectorAngles>\n");
    return text;
}

// Rotation vector of R, from the trace and the skew part (independent of
// Simbody's conversion, which the extension uses). Valid away from a half turn.
SimTK::Vec3 calcRotationVector(const SimTK::Rotation& R) {
    const SimTK::Vec3 skew(R[2][1] - R[1][2], R[0][2] - R[2][0], R[1][0] - R[0][1]);
    const double s = skew.norm() / 2, c = (R[0][0] + R[1][1] + R[2][2] - 1) / 2;
    const double angle = std::atan2(s, c);
    return s > 0 ? skew / (2 * s) * angle : SimTK::Vec3(0);
}

TEST(Extension, LoadsAndItsTypesWorkFromXml) {
    loadExtension(kOk);
    const TypeInfo* rule = Registry::get().find("CentroidFrame");
    ASSERT_NE(rule, nullptr);
    EXPECT_EQ(rule->origin, kOk);
    EXPECT_EQ(Registry::get().find("Segment")->origin, "built-in");

    const Model standard = readModelFile(test::sourcePath("models/knee_right.xml"));
    const Model extended = readModelText(makeExtendedModel(), "extended.xml");
    const TrialReadOptions options;
    const MarkerTrial staticTrial =
        readTrial(test::sourcePath("examples/static_trial.mat"), options);
    const MarkerTrial jump = readTrial(test::sourcePath("examples/jump_dynamic.mat"), options);
    const TrialKinematics a =
        calcTrialKinematics(standard, calcCalibration(standard, staticTrial), jump);
    const TrialKinematics b =
        calcTrialKinematics(extended, calcCalibration(extended, staticTrial), jump);
    const RotationSequence xyz = *RotationSequence::parse("XYZ", "body-fixed");
    for (long f = 0; f < jump.frameCount(); ++f) {
        // A different technical frame must not change anatomical angles.
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(b.joints[0].sets[0](f, c), a.joints[0].sets[0](f, c), 1e-12);
        // The rotation vector of the knee rotation rebuilt from the built-in
        // Grood-Suntay angles (clinical signs -1, 1, 1 undone).
        const SimTK::Vec3 q(-a.joints[0].sets[0](f, 0), a.joints[0].sets[0](f, 1),
                            a.joints[0].sets[0](f, 2));
        const SimTK::Rotation R = SimTK::Rotation(q[0], SimTK::XAxis) *
                                  SimTK::Rotation(q[1], SimTK::YAxis) *
                                  SimTK::Rotation(q[2], SimTK::ZAxis);
        (void)xyz;
        const SimTK::Vec3 expected = calcRotationVector(R);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(b.joints[0].sets[2](f, c), expected[c], 1e-10) << f;
    }
}

TEST(Extension, CliListsAndRunsWithTheExtension) {
    const std::string dir = test::makeTestDir();
    test::writeTextFile(dir + "/extended.xml", makeExtendedModel());
    const test::CliResult info = test::runCli({"-L", kOk, "info"});
    EXPECT_EQ(info.exitCode, 0) << info.err;
    EXPECT_NE(info.out.find("CentroidFrame [TechnicalFrameRule] from " + kOk), std::string::npos)
        << info.out;
    EXPECT_NE(info.out.find("RotationVectorAngles [AngleConvention]"), std::string::npos);
    EXPECT_EQ(test::runCli({"-L", kOk, "print-xml", "RotationVectorAngles"}).exitCode, 0);
    // Without the library the model's types are unknown, with it the run works.
    const std::vector<std::string> run = {"run",
                                          "--model",
                                          dir + "/extended.xml",
                                          "--static",
                                          test::sourcePath("examples/static_trial.mat"),
                                          "--trial",
                                          test::sourcePath("examples/jump_dynamic.mat"),
                                          "--out",
                                          dir + "/o.h5"};
    const test::CliResult without = test::runCli(run);
    EXPECT_EQ(without.exitCode, 1);
    EXPECT_NE(without.err.find("<CentroidFrame>: unknown element"), std::string::npos)
        << without.err;
    std::vector<std::string> with = {"-L", kOk};
    with.insert(with.end(), run.begin(), run.end());
    const test::CliResult ok = test::runCli(with);
    EXPECT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_NE(ok.out.find("rotation_vector (rotation vector, deg)"), std::string::npos) << ok.out;
}

TEST(Extension, RefusesOtherVersionsAndReportsFailedRegistration) {
    try {
        loadExtension(kWrongVersion);
        FAIL() << "loaded an extension built for another version";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(kWrongVersion), std::string::npos) << what;
        EXPECT_NE(what.find("built against jointkin 0.0.0-other"), std::string::npos) << what;
        EXPECT_NE(what.find(std::string("this is jointkin ") + kVersion), std::string::npos)
            << what;
    }
    try {
        loadExtension(kThrows);
        FAIL() << "a throwing registration was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("refuses to register"), std::string::npos) << e.what();
    }
    EXPECT_THROW(loadExtension("/no/such/library.so"), Error);
    EXPECT_THROW(loadExtension(test::sourcePath("README.md")), Error);
    const test::CliResult cli = test::runCli({"-L", kWrongVersion, "info"});
    EXPECT_EQ(cli.exitCode, 1);
    EXPECT_NE(cli.err.find("rebuild the extension"), std::string::npos) << cli.err;
}

}  // namespace
}  // namespace jointkin
