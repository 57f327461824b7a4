// Setup documents: reading (paths, includes, marker maps, units, lab axes,
// processing), their errors, and runs from a setup against the command line.
#include "jointkin/setup.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/result_file.h"
#include "jointkin/run.h"
#include "jointkin/trial_import.h"
#include "jointkin/trial_io.h"
#include "support/h5_reader.h"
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
    EXPECT_NE(message.find("model.xml:2: <Segment>: segment 'thigh' needs a TechnicalFrame and an "
                           "AnatomicalFrame, or a TrackedAnatomicalFrame alone"),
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

TEST(SetupRun, GapFillingAndFilteringAreRecordedOnTheTrial) {
    const std::string dir = test::makeTestDir();
    MarkerTrial t = readTrial(test::sourcePath("examples/jump_dynamic.mat"), {});
    const int s1 = t.findMarker("S1");
    ASSERT_GE(s1, 0);
    t.positions[s1].block(0, 100, 3, 5).setConstant(NAN);   // one 5-frame gap
    t.positions[s1].block(0, 200, 3, 20).setConstant(NAN);  // one 20-frame gap
    writeTrialCsv(t, dir + "/gappy.csv");
    writeTrialCsv(readTrial(test::sourcePath("examples/static_trial.mat"), {}),
                  dir + "/static.csv");
    const std::string path =
        writeSetup(dir,
                   "  <Input units=\"mm\"><GapFill max_frames=\"10\"/><LowPass cutoff_hz=\"6\" "
                   "order=\"2\"/></Input>\n",
                   makeSubject("s01", ".", "static.csv", "gappy.csv"));
    const test::CliResult run = test::runCli({"run", path, "--quiet"});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const test::H5Id out = test::openFile(dir + "/result.h5");
    const std::string trial = "/subjects/s01/trials/gappy";
    auto attribute = [&](const char* name) {
        const std::vector<double> v = test::readDoublesAttribute(out.get(), trial, name);
        return v.size() == 1 ? v[0] : NAN;
    };
    EXPECT_EQ(attribute("gap_fill_max_frames"), 10);
    EXPECT_EQ(attribute("gap_fill_frames_filled"), 5);  // the 5-frame gap
    EXPECT_EQ(attribute("gap_fill_frames_left"), 20);   // the 20-frame gap stays NaN
    EXPECT_EQ(attribute("lowpass_cutoff_hz"), 6);
    EXPECT_EQ(attribute("lowpass_order"), 2);
    EXPECT_NEAR(attribute("lowpass_rate_hz"), 100, 1e-6);  // from the CSV time stamps
}

// The bundled jump resampled to 60 Hz as a TRC with the time printed to 3
// decimals (the case): steps of 0.016 and 0.017 s, median 58.82 Hz.
// The header's DataRate, 60, is the trial's rate, filters it and is recorded.
TEST(SetupRun, TheDeclaredRateOfATrcFiltersTheTrialAndIsRecorded) {
    const std::string dir = test::makeTestDir();
    const MarkerTrial jump = readTrial(test::sourcePath("examples/jump_dynamic.mat"), {});
    std::string text =
        "PathFileType\t4\t(X/Y/Z)\tjump60.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n60\t60\t" +
        std::to_string(jump.frameCount()) + "\t" + std::to_string(jump.markerCount()) +
        "\tmm\nFrame#\tTime";
    std::string axes = "\t";
    for (int m = 0; m < jump.markerCount(); ++m) {
        text += "\t" + jump.labels[m] + "\t\t";
        const std::string n = std::to_string(m + 1);
        axes += "\tX" + n + "\tY" + n + "\tZ" + n;
    }
    text += "\n" + axes + "\n\n";
    for (long f = 0; f < jump.frameCount(); ++f) {
        char field[64];
        std::snprintf(field, sizeof field, "%ld\t%.3f", f + 1, static_cast<double>(f) / 60);
        text += field;
        for (int m = 0; m < jump.markerCount(); ++m)
            for (int c = 0; c < 3; ++c) {
                std::snprintf(field, sizeof field, "\t%.6f", jump.positions[m](c, f) * 1000);
                text += field;
            }
        text += "\n";
    }
    test::writeTextFile(dir + "/jump60.trc", text);
    std::filesystem::copy_file(test::sourcePath("examples/static_trial.mat"), dir + "/static.mat");
    const std::string path =
        writeSetup(dir, "  <Input><LowPass cutoff_hz=\"6\" order=\"2\"/></Input>\n",
                   makeSubject("s01", ".", "static.mat", "jump60.trc"));
    const test::CliResult run = test::runCli({"run", path, "--quiet"});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const test::H5Id out = test::openFile(dir + "/result.h5");
    const std::string trial = "/subjects/s01/trials/jump60";
    EXPECT_EQ(test::readDoublesAttribute(out.get(), trial, "rate_hz"), std::vector<double>{60});
    EXPECT_EQ(test::readStringAttribute(out.get(), trial, "rate_source"), "DataRate");
    EXPECT_EQ(test::readDoublesAttribute(out.get(), trial, "lowpass_rate_hz"),
              std::vector<double>{60});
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

// ---- sides: per-subject models ----------------------------------------------

// A right subject (the bundled trials) and its mirror image through the lab's
// sagittal plane (x -> -x) as a left subject: with knee_left.xml the left knee
// has the right knee's clinical angles. `sideModels` goes into the setup.
std::string writeSideBatch(const std::string& dir, const std::string& sideModels,
                           const std::string& leftSide = " side=\"left\"") {
    const std::string root = std::filesystem::relative(test::sourcePath(""), dir).string();
    for (const char* name : {"static_trial", "jump_dynamic"}) {
        MarkerTrial t = readTrial(test::sourcePath(std::string("examples/") + name + ".mat"), {});
        writeTrialCsv(t, dir + "/r_" + name + ".csv");
        for (Eigen::Matrix3Xd& p : t.positions) p.row(0) *= -1;
        writeTrialCsv(t, dir + "/l_" + name + ".csv");
    }
    auto subject = [](const std::string& id, const std::string& side, const std::string& prefix) {
        return "  <Subject id=\"" + id + "\"" + side + ">\n    <Static path=\"" + prefix +
               "static_trial.csv\"/>\n    <Trial path=\"" + prefix +
               "jump_dynamic.csv\" name=\"jump\"/>\n  </Subject>\n";
    };
    test::writeTextFile(dir + "/setup.xml",
                        "<JointkinSetup>\n  <JointkinModel file=\"" + root +
                            "/models/knee_right.xml\"/>\n" + sideModels +
                            "  <Input units=\"mm\"/>\n  <Output path=\"result.h5\"/>\n" +
                            subject("r01", " side=\"right\"", "r_") +
                            subject("l01", leftSide, "l_") + "</JointkinSetup>\n");
    return dir + "/setup.xml";
}

std::string leftSideModel(const std::string& dir, const std::string& file = "") {
    const std::string model =
        file.empty()
            ? std::filesystem::relative(test::sourcePath("models/knee_left.xml"), dir).string()
            : file;
    return "  <SideModel side=\"left\">\n    <JointkinModel file=\"" + model +
           "\"/>\n  </SideModel>\n";
}

// A dataset, a string attribute and a link of the result file `file`, each
// read with the file opened afresh (runs replace the file between reads).
std::vector<double> readDataset(const std::string& file, const std::string& path) {
    return test::readDoubles(test::openFile(file).get(), path);
}

std::string readTextAttribute(const std::string& file, const std::string& object,
                              const std::string& name) {
    return test::readStringAttribute(test::openFile(file).get(), object, name);
}

// The model SHA-256 readResultFileInfo() gives subject `id` of `file`.
std::string readInfoModel(const std::string& file, const std::string& id) {
    for (const ResultFileInfo::Subject& s : readResultFileInfo(file).subjects)
        if (s.id == id) return s.modelSha256;
    return "(no subject " + id + ")";
}

bool hasObject(const std::string& file, const std::string& path) {
    return test::hasLink(test::openFile(file).get(), path);
}

// Trial names: a file found by a <SubjectPattern> and the same file listed in
// a <Subject> are named alike (the pattern's {trial} field); a file no
// pattern finds keeps its stem; two trials of one subject may not share a name.
std::string writeNamingSetup(const std::string& dir, const std::string& listedTrials) {
    for (const char* subject : {"s01", "s02"}) {
        std::filesystem::create_directories(dir + "/data/" + subject);
        for (const char* file : {"static_trial.mat", "jump_dynamic.mat", "hop_dynamic.mat"})
            test::writeTextFile(dir + "/data/" + subject + "/" + file, "");
    }
    const std::string root = std::filesystem::relative(test::sourcePath(""), dir).string();
    test::writeTextFile(dir + "/setup.xml",
                        "<JointkinSetup>\n  <JointkinModel file=\"" + root +
                            "/models/knee_right.xml\"/>\n  <Output path=\"out.h5\"/>\n"
                            "  <SubjectPattern static=\"data/{subject}/static_trial.mat\"\n"
                            "                  trials=\"data/{subject}/{trial}_dynamic.mat\"/>\n"
                            "  <Subject id=\"s02\">\n"
                            "    <Static path=\"data/s02/static_trial.mat\"/>\n" +
                            listedTrials + "  </Subject>\n</JointkinSetup>\n");
    return dir + "/setup.xml";
}

std::vector<std::string> listTrialNames(const SubjectSpec& subject) {
    std::vector<std::string> names;
    for (const TrialSpec& t : subject.trials) names.push_back(t.name);
    return names;
}

TEST(SetupTrialNames, AListedFileThatAPatternFindsIsNamedAsThePatternNamesIt) {
    const std::string dir = test::makeTestDir();
    const std::string path = writeNamingSetup(dir,
                                              "    <Trial path=\"data/s02/jump_dynamic.mat\"/>\n"
                                              "    <Trial path=\"data/s02/jump_extra.mat\"/>\n"
                                              "    <Trial path=\"data/s02/hop_dynamic.mat\" "
                                              "name=\"hop_fast\"/>\n");
    test::writeTextFile(dir + "/data/s02/jump_extra.mat", "");
    const jointkin::Setup setup = readSetupFile(path);
    ASSERT_EQ(setup.subjects.size(), 2u);
    const SubjectSpec& listed = setup.subjects[0];  // listed subjects come first
    const SubjectSpec& found = setup.subjects[1];
    ASSERT_EQ(listed.id, "s02");
    ASSERT_EQ(found.id, "s01");
    EXPECT_EQ(listTrialNames(found), (std::vector<std::string>{"hop", "jump"}));
    // jump_dynamic.mat: the pattern's {trial}; jump_extra.mat: no pattern
    // finds it, so its stem; name= wins over both.
    EXPECT_EQ(listTrialNames(listed), (std::vector<std::string>{"jump", "jump_extra", "hop_fast"}));
}

// A <SubjectPattern>'s trials are found wherever their folder is: below the
// static pattern's folder (from the listing made for the statics), through a
// linked folder that listing does not enter, and in another tree.
TEST(SetupPatterns, TrialsAreFoundBelowThroughALinkedFolderAndInAnotherTree) {
    const std::string dir = test::makeTestDir();
    namespace fs = std::filesystem;
    for (const char* subject : {"s01", "s02"}) {
        fs::create_directories(dir + "/data/" + subject);
        test::writeTextFile(dir + "/data/" + subject + "/static_trial.mat", "");
        fs::create_directories(dir + "/statics");
        test::writeTextFile(dir + "/statics/" + subject + ".mat", "");
    }
    fs::create_directories(dir + "/data/s01/trials");
    test::writeTextFile(dir + "/data/s01/trials/jump_dynamic.mat", "");
    fs::create_directories(dir + "/elsewhere/s02");
    test::writeTextFile(dir + "/elsewhere/s02/hop_dynamic.mat", "");
    fs::create_directory_symlink(dir + "/elsewhere/s02", dir + "/data/s02/trials");
    const std::string root = fs::relative(test::sourcePath(""), dir).string();
    for (const std::string statics : {"data/{subject}/static_trial.mat", "statics/{subject}.mat"}) {
        SCOPED_TRACE(statics);
        test::writeTextFile(
            dir + "/setup.xml",
            "<JointkinSetup>\n  <JointkinModel file=\"" + root +
                "/models/knee_right.xml\"/>\n  <Output path=\"out.h5\"/>\n"
                "  <SubjectPattern static=\"" +
                statics +
                "\"\n"
                "                  trials=\"data/{subject}/trials/{trial}_dynamic.mat\"/>\n"
                "</JointkinSetup>\n");
        const jointkin::Setup setup = readSetupFile(dir + "/setup.xml");
        ASSERT_EQ(setup.subjects.size(), 2u);
        EXPECT_EQ(setup.subjects[0].id, "s01");
        EXPECT_EQ(listTrialNames(setup.subjects[0]), std::vector<std::string>{"jump"});
        ASSERT_EQ(setup.subjects[0].trials.size(), 1u);
        EXPECT_TRUE(fs::equivalent(setup.subjects[0].trials[0].path,
                                   dir + "/data/s01/trials/jump_dynamic.mat"));
        EXPECT_EQ(setup.subjects[1].id, "s02");
        EXPECT_EQ(listTrialNames(setup.subjects[1]), std::vector<std::string>{"hop"});
        ASSERT_EQ(setup.subjects[1].trials.size(), 1u);
        EXPECT_TRUE(fs::equivalent(setup.subjects[1].trials[0].path,
                                   dir + "/elsewhere/s02/hop_dynamic.mat"));
    }
}

// The trials in the statics' own folder (the statics' listing serves them
// whole), and an absolute trial pattern with a doubled separator before its
// field (that folder is walked as it was before the listing served others).
TEST(SetupPatterns, TrialsBesideTheStaticsAndBehindADoubledSeparatorAreFound) {
    const std::string dir = test::makeTestDir();
    namespace fs = std::filesystem;
    fs::create_directories(dir + "/flat");
    for (const char* subject : {"s01", "s02"}) {
        test::writeTextFile(dir + "/flat/" + subject + "_static.mat", "");
        test::writeTextFile(dir + "/flat/" + subject + "_walk.mat", "");
        fs::create_directories(dir + "/data/" + subject + "/trials");
        test::writeTextFile(dir + "/data/" + subject + "/static_trial.mat", "");
        test::writeTextFile(dir + "/data/" + subject + "/trials/run_dynamic.mat", "");
    }
    const std::string root = fs::relative(test::sourcePath(""), dir).string();
    const std::string model = "<JointkinSetup>\n  <JointkinModel file=\"" + root +
                              "/models/knee_right.xml\"/>\n  <Output path=\"out.h5\"/>\n";
    struct Case {
        std::string statics, trials, trial, file;
    };
    for (const Case& c : {Case{"flat/{subject}_static.mat", "flat/{subject}_{trial}.mat", "walk",
                               "flat/s02_walk.mat"},
                          Case{dir + "/data/{subject}/static_trial.mat",
                               dir + "/data/{subject}/trials//{trial}_dynamic.mat", "run",
                               "data/s02/trials/run_dynamic.mat"}}) {
        SCOPED_TRACE(c.trials);
        test::writeTextFile(dir + "/setup.xml", model + "  <SubjectPattern static=\"" + c.statics +
                                                    "\" trials=\"" + c.trials +
                                                    "\"/>\n</JointkinSetup>\n");
        const jointkin::Setup setup = readSetupFile(dir + "/setup.xml");
        ASSERT_EQ(setup.subjects.size(), 2u);
        for (const SubjectSpec& subject : setup.subjects)
            EXPECT_EQ(listTrialNames(subject), std::vector<std::string>{c.trial}) << subject.id;
        ASSERT_EQ(setup.subjects[1].trials.size(), 1u);
        EXPECT_TRUE(fs::equivalent(setup.subjects[1].trials[0].path, dir + "/" + c.file));
    }
}

TEST(SetupPatterns, AStaticPatternWithoutSubjectFieldIsAnErrorNamingIt) {
    // Found by fuzz_setup_xml: {trial} alone in the static pattern gave no
    // subject id, and std::map::at threw out of the reader (an abort).
    const std::string dir = test::makeTestDir();
    writeNamingSetup(dir, "");
    const std::string path = dir + "/setup.xml";
    std::string text = test::readTextFile(path);
    const std::string from = "static=\"data/{subject}/static_trial.mat\"";
    text.replace(text.find(from), from.size(), "static=\"data/s01/{trial}_dynamic.mat\"");
    test::writeTextFile(path, text);
    test::expectError([&] { readSetupFile(path); },
                      {path + ":4:", "pattern '", "{trial}_dynamic.mat' has no {subject} field"});
}

TEST(SetupTrialNames, TwoTrialsOfASubjectWithOneNameAreAnErrorNamingBothFiles) {
    const std::string dir = test::makeTestDir();
    std::filesystem::create_directories(dir + "/other");
    test::writeTextFile(dir + "/other/jump.mat", "");
    const std::string path = writeNamingSetup(dir,
                                              "    <Trial path=\"data/s02/jump_dynamic.mat\"/>\n"
                                              "    <Trial path=\"other/jump.mat\"/>\n");
    test::expectError([&] { readSetupFile(path); },
                      {path + ":9:", "subject 's02' has two trials named 'jump'",
                       "jump_dynamic.mat and this one", "give one a name="});
}

TEST(SetupSides, ASubjectsSideChoosesTheSideModel) {
    const std::string dir = test::makeTestDir();
    const jointkin::Setup setup = readSetupFile(writeSideBatch(dir, leftSideModel(dir)));
    ASSERT_EQ(setup.subjects.size(), 2u);
    const SubjectSpec& right = setup.subjects[0];
    const SubjectSpec& left = setup.subjects[1];
    EXPECT_EQ(right.side, Side::Right);
    EXPECT_EQ(left.side, Side::Left);
    EXPECT_EQ(setup.modelFor(right).name, "knee_right");
    EXPECT_EQ(setup.modelFor(left).name, "knee_left");
    EXPECT_EQ(std::filesystem::path(setup.modelFileFor(left)).filename(), "knee_left.xml");
    EXPECT_EQ(setup.modelFor(left).joints[0].side, Side::Left);
}

TEST(SetupSides, ASubjectsOwnModelAndAPatternSideAreUsed) {
    const std::string dir = test::makeTestDir();
    const std::string left =
        std::filesystem::relative(test::sourcePath("models/knee_left.xml"), dir).string();
    // The left subject names its model itself and has no side.
    std::string path = writeSideBatch(dir, "", "");
    const std::string anchor = "  <Subject id=\"l01\">\n";
    test::writeTextFile(
        path, test::replaceFirst(test::readTextFile(path), anchor,
                                 anchor + "    <JointkinModel file=\"" + left + "\"/>\n"));
    jointkin::Setup setup = readSetupFile(path);
    EXPECT_EQ(setup.modelFor(setup.subjects[1]).name, "knee_left");
    EXPECT_EQ(setup.subjects[1].side, Side::None);

    // Subjects found by a pattern with side="left" take the left SideModel.
    std::filesystem::create_directories(dir + "/data/p07");
    std::filesystem::copy_file(dir + "/l_static_trial.csv", dir + "/data/p07/static.csv");
    std::filesystem::copy_file(dir + "/l_jump_dynamic.csv", dir + "/data/p07/jump.csv");
    const std::string root = std::filesystem::relative(test::sourcePath(""), dir).string();
    test::writeTextFile(dir + "/pattern.xml",
                        "<JointkinSetup>\n  <JointkinModel file=\"" + root +
                            "/models/knee_right.xml\"/>\n" + leftSideModel(dir) +
                            "  <Input units=\"mm\"/>\n  <Output path=\"p.h5\"/>\n"
                            "  <SubjectPattern side=\"left\" static=\"data/{subject}/static.csv\" "
                            "trials=\"data/{subject}/{trial}.csv\"/>\n</JointkinSetup>\n");
    setup = readSetupFile(dir + "/pattern.xml");
    ASSERT_EQ(setup.subjects.size(), 1u);
    EXPECT_EQ(setup.subjects[0].side, Side::Left);
    EXPECT_EQ(setup.modelFor(setup.subjects[0]).name, "knee_left");
}

TEST(SetupSides, ASideTheModelsCannotServeIsAnError) {
    const std::string dir = test::makeTestDir();
    // No left model: the left subject would get the right knee model.
    std::string message = readSetupError(writeSideBatch(dir, ""));
    EXPECT_NE(message.find("setup.xml:"), std::string::npos) << message;
    EXPECT_NE(message.find("side=\"left\""), std::string::npos) << message;
    EXPECT_NE(message.find("subject 'l01'"), std::string::npos) << message;
    EXPECT_NE(message.find("right joint 'knee'"), std::string::npos) << message;
    EXPECT_NE(message.find("knee_right.xml"), std::string::npos) << message;
    EXPECT_EQ(message.find("r01"), std::string::npos) << message;  // the right one is fine

    // Two models for one side.
    message = readSetupError(writeSideBatch(dir, leftSideModel(dir) + leftSideModel(dir)));
    EXPECT_NE(message.find("a second <SideModel> for side left"), std::string::npos) << message;

    // A SideModel whose model is of the other side.
    const std::string right =
        std::filesystem::relative(test::sourcePath("models/knee_right.xml"), dir).string();
    message = readSetupError(writeSideBatch(dir, leftSideModel(dir, right)));
    EXPECT_NE(message.find("subject 'l01'"), std::string::npos) << message;
}

TEST(SetupSides, TheSummaryOfEachSubjectUsesItsOwnModel) {
    const std::string dir = test::makeTestDir();
    test::writeTextFile(
        dir + "/left_knee.xml",
        test::replaceFirst(test::readTextFile(test::sourcePath("models/knee_left.xml")),
                           "<Joint name=\"knee\"", "<Joint name=\"left_knee\""));
    const test::CliResult run =
        test::runCli({"run", writeSideBatch(dir, leftSideModel(dir, "left_knee.xml"))});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const size_t r01 = run.out.find("subject r01"), l01 = run.out.find("subject l01");
    ASSERT_NE(r01, std::string::npos) << run.out;
    ASSERT_NE(l01, std::string::npos) << run.out;
    const std::string right = run.out.substr(r01, l01 > r01 ? l01 - r01 : std::string::npos);
    const std::string leftPart = run.out.substr(l01, r01 > l01 ? r01 - l01 : std::string::npos);
    EXPECT_NE(right.find("  knee (grood_suntay"), std::string::npos) << run.out;
    EXPECT_NE(leftPart.find("  left_knee (grood_suntay"), std::string::npos) << run.out;
    EXPECT_EQ(right.find("left_knee"), std::string::npos) << run.out;
}

TEST(SetupSides, LeftAndRightSubjectsRunResumeAndMergeWithTheirOwnModels) {
    const std::string dir = test::makeTestDir();
    const std::string path = writeSideBatch(dir, leftSideModel(dir));
    test::CliResult run = test::runCli({"run", path, "--quiet"});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const std::string out = dir + "/result.h5";

    // The mirrored left knee has the right knee's angles, in both sets.
    for (const char* set : {"grood_suntay", "cardan_zyx"}) {
        const std::vector<double> r =
            readDataset(out, std::string("/subjects/r01/trials/jump/joints/knee/") + set);
        const std::vector<double> l =
            readDataset(out, std::string("/subjects/l01/trials/jump/joints/knee/") + set);
        ASSERT_EQ(r.size(), 247u * 3);
        ASSERT_EQ(l.size(), r.size());
        double worst = 0;
        for (size_t i = 0; i < r.size(); ++i) worst = std::max(worst, std::abs(r[i] - l[i]));
        EXPECT_LT(worst, 1e-9) << set;  // degrees
    }
    // Each subject records its side and model; the file holds both models.
    EXPECT_EQ(readTextAttribute(out, "/subjects/l01", "side"), "left");
    EXPECT_EQ(readTextAttribute(out, "/subjects/r01", "side"), "right");
    EXPECT_EQ(readTextAttribute(out, "/subjects/l01/trials/jump/joints/knee/grood_suntay", "side"),
              "left");
    const std::string leftSha =
        calcSha256(test::readTextFile(test::sourcePath("models/knee_left.xml")));
    const std::string rightSha =
        calcSha256(test::readTextFile(test::sourcePath("models/knee_right.xml")));
    EXPECT_EQ(readTextAttribute(out, "/subjects/l01", "model_sha256"), leftSha);
    EXPECT_EQ(readTextAttribute(out, "/subjects/r01", "model_sha256"), rightSha);
    EXPECT_NE(readTextAttribute(out, "/subjects/l01", "model_file").find("knee_left.xml"),
              std::string::npos);
    EXPECT_TRUE(hasObject(out, "/provenance/models/" + leftSha));
    EXPECT_TRUE(hasObject(out, "/provenance/models/" + rightSha));
    const ResultFileInfo info = readResultFileInfo(out);
    ASSERT_EQ(info.subjects.size(), 2u);

    // Run again: both are finished with their own models.
    run = test::runCli({"run", path});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    EXPECT_NE(run.out.find("2 subjects taken from an earlier run"), std::string::npos) << run.out;

    // A changed left model recomputes the left subject only.
    std::string changed = test::readTextFile(test::sourcePath("models/knee_left.xml"));
    changed += "<!-- edited -->\n";
    test::writeTextFile(dir + "/knee_left_edited.xml", changed);
    const std::string edited = writeSideBatch(dir, leftSideModel(dir, "knee_left_edited.xml"));
    run = test::runCli({"run", edited});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    EXPECT_NE(run.err.find("subject 'l01' was made with another model"), std::string::npos)
        << run.err;
    EXPECT_EQ(run.err.find("subject 'r01' was made"), std::string::npos) << run.err;
    EXPECT_NE(run.out.find("1 subjects taken from an earlier run"), std::string::npos) << run.out;
    EXPECT_EQ(readTextAttribute(out, "/subjects/l01", "model_sha256"), calcSha256(changed));

    // Shards made with different models merge, each subject keeping its model.
    const std::string shard1 = dir + "/shard1.h5", shard2 = dir + "/shard2.h5";
    std::filesystem::remove(out);
    writeSideBatch(dir, leftSideModel(dir));  // the shipped left model again
    ASSERT_EQ(test::runCli({"run", path, "--shard", "1/2", "--out", shard1, "--quiet"}).exitCode,
              0);
    ASSERT_EQ(test::runCli({"run", path, "--shard", "2/2", "--out", shard2, "--quiet"}).exitCode,
              0);
    EXPECT_FALSE(std::filesystem::exists(out));  // a shard never writes the setup's output
    const std::string merged = dir + "/merged.h5";
    run = test::runCli({"merge", "-o", merged, shard1, shard2});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    EXPECT_EQ(readTextAttribute(merged, "/subjects/l01", "model_sha256"), leftSha);
    EXPECT_EQ(readTextAttribute(merged, "/subjects/r01", "model_sha256"), rightSha);
    EXPECT_TRUE(hasObject(merged, "/provenance/models/" + leftSha));
    EXPECT_TRUE(hasObject(merged, "/provenance/models/" + rightSha));
    EXPECT_EQ(readDataset(merged, "/subjects/l01/trials/jump/joints/knee/grood_suntay"),
              readDataset(shard2, "/subjects/l01/trials/jump/joints/knee/grood_suntay"));

    // A layout 1.0 shard (one model, in /provenance/model_xml only, and no
    // per-subject model attributes) merges too: its subject gets that model.
    {
        const hid_t f = H5Fopen(shard1.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        ASSERT_GE(f, 0);
        EXPECT_GE(H5Ldelete(f, "/provenance/models", H5P_DEFAULT), 0);
        EXPECT_GE(H5Adelete_by_name(f, "/subjects/r01", "model_sha256", H5P_DEFAULT), 0);
        EXPECT_GE(H5Adelete_by_name(f, "/subjects/r01", "model_file", H5P_DEFAULT), 0);
        H5Fclose(f);
    }
    std::filesystem::remove(merged);
    run = test::runCli({"merge", "-o", merged, shard2, shard1});
    ASSERT_EQ(run.exitCode, 0) << run.err;
    EXPECT_EQ(readInfoModel(merged, "r01"), rightSha);  // the 1.0 file's one model
    EXPECT_EQ(
        test::readStringDataset(test::openFile(merged).get(), "/provenance/models/" + rightSha),
        test::readTextFile(test::sourcePath("models/knee_right.xml")));
    EXPECT_TRUE(hasObject(merged, "/provenance/models/" + leftSha));
}

}  // namespace
}  // namespace jointkin
