// `jointkin inspect`: the report on the bundled TRC, a public C3D sample, the
// CSV export, and the exit codes.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::LengthUnit;
using jointkin::MarkerTrial;
using jointkin::TrialReadOptions;
namespace test = jointkin::test;

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

using jointkin::test::parseMarkerTable;

void expectSameTrial(const MarkerTrial& a, const MarkerTrial& b) {
    ASSERT_EQ(a.labels, b.labels);
    ASSERT_EQ(a.time_s, b.time_s);
    for (int m = 0; m < a.markerCount(); ++m) {
        long differences = 0;
        for (Eigen::Index k = 0; k < a.positions[m].size(); ++k) {
            const double x = a.positions[m](k), y = b.positions[m](k);
            differences += (std::isnan(x) && std::isnan(y)) || x == y ? 0 : 1;
        }
        EXPECT_EQ(differences, 0) << a.labels[m];
    }
}

TEST(Inspect, BundledTrc) {
    const std::string path = test::sourcePath("examples/jump_dynamic.trc");
    const test::CliResult r = test::runCli({"inspect", path});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    for (const std::string& part :
         {"file:     " + path + "\n", std::string("format:   OpenSim TRC\n"),
          std::string("frames:   247\n"), std::string("rate:     100 Hz (from DataRate)\n"),
          std::string("time:     0.000 s to 2.460 s\n"),
          std::string("unit:     mm (declared by the file)\n"), std::string("markers:  6\n")})
        EXPECT_TRUE(contains(r.out, part)) << "lacks '" << part << "' in\n" << r.out;
    EXPECT_EQ(parseMarkerTable(r.out),
              (std::map<std::string, long>{
                  {"T1", 0}, {"T2", 0}, {"T3", 0}, {"S1", 0}, {"S2", 0}, {"S3", 0}}));
    EXPECT_TRUE(contains(r.out, "  T1             0       0.0%\n")) << r.out;
}

TEST(Inspect, C3dSample) {
    const std::string path = test::dataPath("c3d/sample01/Eb015pi.c3d");
    const test::CliResult r = test::runCli({"inspect", path});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "format:   C3D\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "frames:   450\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "rate:     50 Hz (from POINT:RATE)\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "markers:  26\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "unit:     mm (declared by the file)\n")) << r.out;
    // The table holds every label with the missing count of the trial.
    const MarkerTrial trial = jointkin::readTrial(path, TrialReadOptions{});
    const std::map<std::string, long> table = parseMarkerTable(r.out);
    ASSERT_EQ(table.size(), 26u) << r.out;
    long missingTotal = 0;
    for (int m = 0; m < trial.markerCount(); ++m) {
        long missing = 0;
        for (Eigen::Index f = 0; f < trial.positions[m].cols(); ++f)
            missing += trial.positions[m].col(f).hasNaN() ? 1 : 0;
        ASSERT_EQ(table.count(trial.labels[m]), 1u) << trial.labels[m];
        EXPECT_EQ(table.at(trial.labels[m]), missing) << trial.labels[m];
        missingTotal += missing;
    }
    EXPECT_GT(missingTotal, 0);  // the sample has gaps, so the count is exercised
}

TEST(Inspect, AViconFileListsItsAnglesAndAnalogChannelsApartFromTheMarkers) {
    const std::string path = test::dataPath("vicon/FunctionalStatic.c3d");
    const test::CliResult r = test::runCli({"inspect", path});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const MarkerTrial trial = jointkin::readTrial(path, TrialReadOptions{});
    EXPECT_TRUE(contains(r.out, "markers:  " + std::to_string(trial.markerCount()) + "\n"))
        << r.out;
    const std::map<std::string, long> markers = parseMarkerTable(r.out);
    EXPECT_EQ(markers.size(), static_cast<size_t>(trial.markerCount()));
    EXPECT_EQ(markers.count("LKneeAngles"), 0u);
    EXPECT_EQ(markers.count("LKNE"), 1u);
    EXPECT_TRUE(contains(r.out, "\nangles: 12 points at 120 Hz (POINT:ANGLES), not markers"))
        << r.out;
    EXPECT_TRUE(contains(r.out, "  LKneeAngles          deg     ")) << r.out;
    EXPECT_TRUE(contains(r.out, "\nanalog: 36 channels at ")) << r.out;
    EXPECT_TRUE(contains(r.out, "  PF1Mx            Nmm\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "  EMG1             V\n")) << r.out;
}

TEST(Inspect, CsvOptionWritesATrialThatReadsBackExactly) {
    const std::string dir = test::makeTestDir("out");
    for (const std::string& source : {test::sourcePath("examples/jump_dynamic.trc"),
                                      test::dataPath("c3d/sample01/Eb015pi.c3d")}) {
        SCOPED_TRACE(source);
        const std::string out = dir + "/export.csv";
        const test::CliResult r = test::runCli({"inspect", source, "--csv", out});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_TRUE(contains(r.out, "wrote " + out)) << r.out;
        TrialReadOptions mm;
        mm.unit = LengthUnit::Millimetre;
        expectSameTrial(jointkin::readCsvTrial(out, mm),
                        jointkin::readTrial(source, TrialReadOptions{}));

        // Inspecting the export: no unit in a CSV, so mm is assumed and said so.
        const test::CliResult again = test::runCli({"inspect", out});
        ASSERT_EQ(again.exitCode, 0) << again.err;
        EXPECT_TRUE(contains(again.out, "format:   CSV (wide)\n")) << again.out;
        EXPECT_TRUE(contains(again.out, "unit:     mm (assumed; the file declares none)\n"))
            << again.out;
        EXPECT_EQ(parseMarkerTable(again.out), parseMarkerTable(r.out));
    }
}

TEST(Inspect, UnitsOptionIsReportedAndAConflictFails) {
    const std::string dir = test::makeTestDir("out");
    const std::string csv = dir + "/trial.csv";
    test::writeTextFile(csv, "time,A_X,A_Y,A_Z\n0,1,2,3\n0.5,1,2,\n");
    const test::CliResult r = test::runCli({"inspect", csv, "--units", "cm"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "unit:     cm (from --units)\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "rate:     2 Hz (from time column)\n")) << r.out;
    EXPECT_EQ(parseMarkerTable(r.out), (std::map<std::string, long>{{"A", 1}})) << r.out;
    EXPECT_TRUE(contains(r.out, " 50.0%\n")) << r.out;

    const std::string trc = test::sourcePath("examples/jump_dynamic.trc");
    const test::CliResult conflict = test::runCli({"inspect", trc, "--units", "m"});
    EXPECT_EQ(conflict.exitCode, 1);
    EXPECT_TRUE(contains(conflict.err, "jointkin: error: " + trc)) << conflict.err;
    EXPECT_TRUE(contains(conflict.err, "'mm'")) << conflict.err;
}

// The case: 60 Hz with the time printed to 3 decimals. The median
// step, 0.017 s, would say 58.82 Hz; the header's DataRate says 60.
TEST(Inspect, TheDeclaredRateOfATrcIsShownWithItsSource) {
    const std::string path = test::makeTestDir("out") + "/sixty.trc";
    std::string text =
        "PathFileType\t4\t(X/Y/Z)\tsixty.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n60\t60\t31\t1\tmm\n"
        "Frame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\n";
    for (int f = 0; f < 31; ++f) {
        char row[64];
        std::snprintf(row, sizeof row, "%d\t%.3f\t1\t2\t3\n", f + 1, f / 60.0);
        text += row;
    }
    test::writeTextFile(path, text);
    const test::CliResult r = test::runCli({"inspect", path});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "rate:     60 Hz (from DataRate)\n")) << r.out;
}

TEST(Inspect, OneFrameStaticTrialHasNoRate) {
    const test::CliResult r =
        test::runCli({"inspect", test::sourcePath("examples/static_trial.mat")});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "format:   MATLAB .mat\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "frames:   1\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "rate:     n/a")) << r.out;
    EXPECT_EQ(parseMarkerTable(r.out).size(), 12u) << r.out;
}

TEST(Inspect, MissingFileFailsNamingIt) {
    const std::string path = test::makeTestDir("in") + "/absent.trc";
    const test::CliResult r = test::runCli({"inspect", path});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(contains(r.err, "jointkin: error: " + path)) << r.err;
    EXPECT_EQ(r.out, "");
}

TEST(Inspect, BadCsvFailsNamingFileLineAndColumn) {
    const std::string path = test::makeTestDir("in") + "/bad.csv";
    test::writeTextFile(path, "time,A_X,A_Y,A_Z\n0,1,2,3\n0.01,1,two,3\n");
    const test::CliResult r = test::runCli({"inspect", path});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(contains(r.err, "jointkin: error: " + path + ":3: column 3 (A_Y)")) << r.err;
}

TEST(Inspect, UnsupportedExtensionFails) {
    const std::string path = test::makeTestDir("in") + "/trial.txt";
    test::writeTextFile(path, "nothing");
    const test::CliResult r = test::runCli({"inspect", path});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(contains(r.err, "unsupported trial file type")) << r.err;
}

TEST(Inspect, UsageErrorsExitTwo) {
    const std::string trc = test::sourcePath("examples/jump_dynamic.trc");
    const std::vector<std::vector<std::string>> cases = {
        {"inspect"},
        {"inspect", trc, "--frobnicate"},
        {"inspect", trc, "--units", "furlong"},
        {"inspect", trc, "--units"},
        {"inspect", trc, "--csv"},
        {"inspect", trc, trc},
    };
    for (const std::vector<std::string>& args : cases) {
        const test::CliResult r = test::runCli(args);
        EXPECT_EQ(r.exitCode, 2) << args.size() << " " << r.err;
        EXPECT_TRUE(contains(r.err, "jointkin inspect: ")) << r.err;
        EXPECT_TRUE(contains(r.err, "--help")) << r.err;
    }
}

TEST(Inspect, HelpExitsZero) {
    const test::CliResult r = test::runCli({"inspect", "--help"});
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_TRUE(contains(r.out, "usage: jointkin inspect FILE")) << r.out;
    EXPECT_TRUE(contains(r.out, "--csv OUT.csv")) << r.out;
}

}  // namespace
