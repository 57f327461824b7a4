// Setup documents: reading (paths, includes, marker maps, units, lab axes,
// processing), their errors, and runs from a setup against the command line.
#include "jointkin/setup.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/run.h"
#include "jointkin/trial_checks.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

// A setup in `dir` whose model and trials are the bundled ones, addressed
// relative to the setup file.
std::string writeSetup(const std::string& dir, const std::string& inputAndMap,
                       const std::string& subjects) {
    const std::string root = std::filesystem::relative(test::sourcePath(""), dir).string();
    const std::string text =
        "<JointkinSetup>\n"
        "  <JointkinModel file=\"" +
        root + "/models/knee_right.xml\"/>\n" + inputAndMap + "  <Output path=\"result.h5\"/>\n" +
        subjects + "</JointkinSetup>\n";
    test::writeTextFile(dir + "/setup.xml", text);
    return dir + "/setup.xml";
}

std::string makeSubject(const std::string& id, const std::string& root,
                        const std::string& staticFile, const std::string& trialFile) {
    return "  <Subject id=\"" + id + "\">\n    <Static path=\"" + root + "/" + staticFile +
           "\"/>\n    <Trial path=\"" + root + "/" + trialFile + "\"/>\n  </Subject>\n";
}

TEST(Setup, ReadsModelPathsMapAndProcessing) {
    const std::string dir = test::makeTestDir();
    const std::string root = std::filesystem::relative(test::sourcePath(""), dir).string();
    const std::string path = writeSetup(
        dir,
        "  <Input units=\"mm\" lab_axes=\"y-up\"><GapFill max_frames=\"8\"/><LowPass "
        "cutoff_hz=\"6\"/></Input>\n"
        "  <MarkerMap><Map from=\"RTHI1\" to=\"T1\"/></MarkerMap>\n",
        makeSubject("s01", root, "examples/static_trial.mat", "examples/jump_dynamic.mat"));
    const jointkin::Setup setup = readSetupFile(path);
    EXPECT_EQ(setup.model.name, "knee_right");
    EXPECT_EQ(*setup.inputUnit, LengthUnit::Millimetre);
    EXPECT_EQ(setup.processing.gapFillMaxFrames, 8);
    EXPECT_EQ(setup.processing.lowpassCutoff_hz, 6);
    EXPECT_EQ(setup.processing.lowpassOrder, 4);
    ASSERT_EQ(setup.markerMap.size(), 1u);
    EXPECT_EQ(setup.markerMap[0].second, "T1");
    // Paths resolve against the setup's folder.
    EXPECT_EQ(std::filesystem::weakly_canonical(setup.outputPath),
              std::filesystem::weakly_canonical(dir + "/result.h5"));
    ASSERT_EQ(setup.subjects.size(), 1u);
    EXPECT_TRUE(std::filesystem::exists(setup.subjects[0].staticPath))
        << setup.subjects[0].staticPath;
    EXPECT_EQ(setup.subjects[0].trials[0].name, "jump_dynamic");
    // y-up: new Z is old Y.
    const SimTK::Vec3 up = setup.R_LabFile * SimTK::Vec3(0, 1, 0);
    EXPECT_NEAR(up[2], 1, 1e-15);
}

std::string readSetupError(const std::string& path) {
    try {
        readSetupFile(path);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "no error";
    return "";
}

TEST(Setup, ReportsEveryProblemWithFileAndLine) {
    const std::string dir = test::makeTestDir();
    const std::string path =
        writeSetup(dir, "  <Input units=\"inch\" lab_axes=\"x,x,y\"/>\n",
                   "  <Subject id=\"a\"><Static path=\"s.mat\"/><Trial path=\"t.mat\"/>"
                   "<Trial path=\"other/t.mat\"/></Subject>\n"
                   "  <Subject id=\"a\"><Static path=\"s.mat\"/></Subject>\n");
    const std::string message = readSetupError(path);
    EXPECT_NE(message.find("setup.xml:3: <Input units=...>: 'inch' is not one of: mm, cm, m"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("'x,x,y'"), std::string::npos) << message;
    EXPECT_NE(message.find("two trials named 't'"), std::string::npos) << message;
    EXPECT_NE(message.find("subject 'a' is listed twice"), std::string::npos) << message;
    EXPECT_NE(message.find("setup.xml:6: <Subject>: needs at least 1 Trial"), std::string::npos)
        << message;
}

TEST(Setup, AnErrorInTheIncludedModelNamesTheModelFile) {
    const std::string dir = test::makeTestDir();
    test::writeTextFile(
        dir + "/model.xml",
        "<JointkinModel name=\"m\">\n  <Segment name=\"thigh\"/>\n</JointkinModel>\n");
    test::writeTextFile(
        dir + "/setup.xml",
        "<JointkinSetup>\n  <JointkinModel file=\"model.xml\"/>\n  <Output path=\"o.h5\"/>\n"
        "  <Subject id=\"a\"><Static path=\"s.mat\"/><Trial path=\"t.mat\"/></Subject>\n"
        "</JointkinSetup>\n");
    const std::string message = readSetupError(dir + "/setup.xml");
    EXPECT_NE(message.find("model.xml:2: <Segment>: needs exactly 1 TechnicalFrame"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("model.xml:1: <JointkinModel>: needs at least 1 Joint"),
              std::string::npos)
        << message;
}

TEST(SetupRun, MatchesTheCommandLineAndAYUpLab) {
    const std::string dir = test::makeTestDir();
    // The bundled trials rotated into a Y-up lab (new Y = old Z): the setup
    // rotates them back at import, so the angles must not change.
    const SimTK::Rotation R_YupZup =
        *parseLabAxes("x,z,-y");  // new X = x, new Y = old z, new Z = -old y
    for (const char* name : {"static_trial", "jump_dynamic"}) {
        MarkerTrial t = readTrial(test::sourcePath(std::string("examples/") + name + ".mat"), {});
        applyLabRotation(t, R_YupZup);
        writeTrialCsv(t, dir + "/" + name + ".csv");
    }
    const std::string path =
        writeSetup(dir, "  <Input units=\"mm\" lab_axes=\"x,-z,y\"/>\n",
                   makeSubject("s01", ".", "static_trial.csv", "jump_dynamic.csv"));
    const jointkin::Setup setup = readSetupFile(path);
    const test::CliResult run = test::runCli({"run", path});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    // Reference: the library on the original Z-up files.
    const Model& model = setup.model;
    const Calibration c =
        calcCalibration(model, readTrial(test::sourcePath("examples/static_trial.mat"), {}));
    const TrialKinematics k =
        calcTrialKinematics(model, c, readTrial(test::sourcePath("examples/jump_dynamic.mat"), {}));
    const MarkerTrial rotatedBack =
        readSetupTrial(setup, setup.subjects[0], setup.subjects[0].trials[0].path);
    const TrialKinematics k2 = calcTrialKinematics(
        model,
        calcCalibration(model,
                        readSetupTrial(setup, setup.subjects[0], setup.subjects[0].staticPath)),
        rotatedBack);
    for (long f = 0; f < 247; ++f)
        for (int col = 0; col < 3; ++col)
            ASSERT_NEAR(k2.joints[0].sets[0](f, col), k.joints[0].sets[0](f, col),
                        test::tol::kExactAngle_rad);
    EXPECT_TRUE(std::filesystem::exists(setup.outputPath));
}

TEST(SetupRun, AFailingSubjectIsRecordedAndTheOthersGoOn) {
    const std::string dir = test::makeTestDir();
    const std::string root = std::filesystem::relative(test::sourcePath(""), dir).string();
    const std::string path = writeSetup(
        dir, "",
        makeSubject("good", root, "examples/static_trial.mat", "examples/jump_dynamic.mat") +
            makeSubject("broken", root, "examples/static_trial.mat", "examples/no_such_trial.mat"));
    const test::CliResult run = test::runCli({"run", path});
    EXPECT_EQ(run.exitCode, 3) << run.err;
    EXPECT_NE(run.err.find("subject broken failed"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("no_such_trial.mat"), std::string::npos) << run.err;
    EXPECT_NE(run.out.find("1 of 2 subjects"), std::string::npos) << run.out;
    EXPECT_TRUE(std::filesystem::exists(dir + "/result.h5"));

    const std::string allBad = writeSetup(
        dir, "",
        makeSubject("broken", root, "examples/static_trial.mat", "examples/no_such_trial.mat"));
    std::filesystem::remove(dir + "/result.h5");
    EXPECT_EQ(test::runCli({"run", allBad}).exitCode, 1);
    EXPECT_FALSE(std::filesystem::exists(dir + "/result.h5"));
}

TEST(SetupRun, MarkerMapRenamesFileLabels) {
    const std::string dir = test::makeTestDir();
    MarkerTrial t = readTrial(test::sourcePath("examples/jump_dynamic.mat"), {});
    for (std::string& label : t.labels) label = "RX_" + label;
    MarkerMap map;
    for (const char* m : {"T1", "T2", "T3", "S1", "S2", "S3"})
        map.emplace_back(std::string("RX_") + m, m);
    applyMarkerMap(t, map);
    EXPECT_GE(t.findMarker("T1"), 0);
    EXPECT_LT(t.findMarker("RX_T1"), 0);
    map.emplace_back("S1", "T2");  // would give two markers named T2
    MarkerTrial clash = readTrial(test::sourcePath("examples/jump_dynamic.mat"), {});
    EXPECT_THROW(applyMarkerMap(clash, {{"S1", "T2"}}), Error);
}

}  // namespace
}  // namespace jointkin
