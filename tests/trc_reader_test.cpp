// readTrcTrial on .trc text written by hand here, and readTrial's dispatch.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::test::expectError;

using jointkin::Error;
using jointkin::LengthUnit;
using jointkin::MarkerTrial;
using jointkin::readTrcTrial;
using jointkin::TrialReadOptions;

// Header lines 1-5 (tab separated, the standard) for `markers` and `units`.
std::string makeTrcHeader(const std::vector<std::string>& markers, const std::string& units,
                          int frameCount) {
    std::string names = "Frame#\tTime", axes = "\t";
    for (size_t m = 0; m < markers.size(); ++m) {
        names += "\t" + markers[m] + "\t\t";
        const std::string n = std::to_string(m + 1);
        axes += "\tX" + n + "\tY" + n + "\tZ" + n;
    }
    return "PathFileType\t4\t(X/Y/Z)\ttrial.trc\n"
           "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
           "OrigDataStartFrame\tOrigNumFrames\n"
           "100\t100\t" +
           std::to_string(frameCount) + "\t" + std::to_string(markers.size()) + "\t" + units +
           "\t100\t1\t" + std::to_string(frameCount) + "\n" + names + "\n" + axes + "\n";
}

// Writes `text` to <test dir>/<name> and returns the path.
std::string writeTrc(const std::string& text, const std::string& name = "trial.trc") {
    const std::string path = jointkin::test::makeTestDir() + "/" + name;
    jointkin::test::writeTextFile(path, text);
    return path;
}

// Three frames of two markers, mm, tab separated; row 2 ends in stray tabs.
const std::string kTabTrc = makeTrcHeader({"LAT_KNEE", "MED_KNEE"}, "mm", 3) +
                            "\n"
                            "1\t0.000\t293.3926\t495.8734\t499.9116\t406.9175\t495.8\t486.6986\n"
                            "2\t0.010\t294.5\t496.25\t498.125\t407.0\t496.0\t486.5\t\t\n"
                            "3\t0.020\t295\t497\t497\t408.0625\t497.5\t-1.5e2\n";

const double kLatKnee_mm[3][3] = {
    {293.3926, 495.8734, 499.9116}, {294.5, 496.25, 498.125}, {295, 497, 497}};
const double kMedKnee_mm[3][3] = {
    {406.9175, 495.8, 486.6986}, {407.0, 496.0, 486.5}, {408.0625, 497.5, -150}};

void expectKneeValues(const MarkerTrial& trial) {
    ASSERT_EQ(trial.labels, (std::vector<std::string>{"LAT_KNEE", "MED_KNEE"}));
    EXPECT_EQ(trial.time_s, (std::vector<double>{0.0, 0.01, 0.02}));
    EXPECT_EQ(trial.fileUnit, LengthUnit::Millimetre);
    EXPECT_EQ(trial.unitSource, "file");
    for (int f = 0; f < 3; ++f)
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(trial.positions[0](c, f), kLatKnee_mm[f][c] * 1e-3) << f << "," << c;
            EXPECT_EQ(trial.positions[1](c, f), kMedKnee_mm[f][c] * 1e-3) << f << "," << c;
        }
}

// Replaces every tab of `text` with `blanks`.
std::string replaceTabs(const std::string& text, const std::string& blanks) {
    std::string out;
    for (char c : text) out += c == '\t' ? blanks : std::string(1, c);
    return out;
}

TEST(TrcReader, ReadsTabSeparatedFileInMetres) {
    const std::string path = writeTrc(kTabTrc);
    const MarkerTrial trial = readTrcTrial(path, {});
    EXPECT_EQ(trial.sourceFile, path);
    expectKneeValues(trial);
}

TEST(TrcReader, ReadsSpaceSeparatedFile) {
    // No blank cells in this copy: runs of spaces cannot hold an empty field.
    expectKneeValues(readTrcTrial(writeTrc(replaceTabs(kTabTrc, "  ")), {}));
}

TEST(TrcReader, AcceptsCrlfAndTrailingEmptyLines) {
    std::string crlf;
    for (char c : kTabTrc + "\n\n") crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    expectKneeValues(readTrcTrial(writeTrc(crlf), {}));
}

TEST(TrcReader, MetreFileKeepsNumbers) {
    const std::string path = writeTrc(makeTrcHeader({"A"}, "m", 1) + "1\t0.5\t0.25\t-1.125\t3\n");
    const MarkerTrial trial = readTrcTrial(path, {});
    EXPECT_EQ(trial.fileUnit, LengthUnit::Metre);
    EXPECT_EQ(trial.positions[0].col(0), Eigen::Vector3d(0.25, -1.125, 3));
    EXPECT_EQ(trial.time_s, std::vector<double>{0.5});
}

TEST(TrcReader, BlankAndNanFieldsAreMissing) {
    const std::string path = writeTrc(makeTrcHeader({"A", "B"}, "mm", 4) +
                                      "1\t0\t1\t2\t3\t4\t5\t6\n"
                                      "2\t0.01\t1\t\t3\t4\t5\t6\n"
                                      "3\t0.02\tNaN\tNaN\tNaN\t4\t5\t6\n"
                                      "4\t0.03\t1\t2\t3\tnan\t5\t6\n");
    const MarkerTrial trial = readTrcTrial(path, {});
    const Eigen::Matrix3Xd& a = trial.positions[0];
    const Eigen::Matrix3Xd& b = trial.positions[1];
    EXPECT_FALSE(a.col(0).array().isNaN().any());
    // One missing coordinate makes the whole sample missing.
    EXPECT_TRUE(a.col(1).array().isNaN().all());
    EXPECT_TRUE(a.col(2).array().isNaN().all());
    EXPECT_FALSE(a.col(3).array().isNaN().any());
    EXPECT_FALSE(b.leftCols(3).array().isNaN().any());
    EXPECT_TRUE(b.col(3).array().isNaN().all());
    EXPECT_EQ(b.col(2), Eigen::Vector3d(4e-3, 5e-3, 6e-3));
}

TEST(TrcReader, MissingTrailingColumnsAreMissingSamples) {
    const std::string path = writeTrc(makeTrcHeader({"A", "B"}, "mm", 2) +
                                      "1\t0\t1\t2\t3\n"
                                      "2\t0.01\t1\t2\t3\t4\n");
    const MarkerTrial trial = readTrcTrial(path, {});
    EXPECT_EQ(trial.positions[0].col(0), Eigen::Vector3d(1e-3, 2e-3, 3e-3));
    EXPECT_TRUE(trial.positions[1].array().isNaN().all());
}

TEST(TrcReader, ZerosAreKeptAsPositions) {
    const std::string path = writeTrc(makeTrcHeader({"A"}, "mm", 1) + "1\t0\t0\t0\t0\n");
    EXPECT_EQ(readTrcTrial(path, {}).positions[0].col(0), Eigen::Vector3d::Zero());
}

TEST(TrcReader, UsesAgreeingOption) {
    TrialReadOptions options;
    options.unit = LengthUnit::Millimetre;
    expectKneeValues(readTrcTrial(writeTrc(kTabTrc), options));
}

TEST(TrcReader, BadNumberIsErrorWithLineAndColumn) {
    // Header 5 lines + blank line 6; the bad field is on line 8, column 5.
    const std::string path = writeTrc(makeTrcHeader({"A"}, "mm", 2) +
                                      "\n"
                                      "1\t0\t1\t2\t3\n"
                                      "2\t0.01\t1\t2\t3.x\n");
    expectError([&] { readTrcTrial(path, {}); }, {path + ":8", "column 5", "A Z", "'3.x'"});
}

TEST(TrcReader, BadTimeIsError) {
    const std::string path = writeTrc(makeTrcHeader({"A"}, "mm", 1) + "1\tnoon\t1\t2\t3\n");
    expectError([&] { readTrcTrial(path, {}); }, {path + ":6", "column 2 (Time)"});
}

TEST(TrcReader, TooManyFieldsIsError) {
    const std::string path = writeTrc(makeTrcHeader({"A"}, "mm", 1) + "1\t0\t1\t2\t3\t4\n");
    expectError([&] { readTrcTrial(path, {}); }, {path + ":6", "column 6", "6 fields"});
}

TEST(TrcReader, UnknownUnitsIsError) {
    const std::string path = writeTrc(makeTrcHeader({"A"}, "furlong", 1) + "1\t0\t1\t2\t3\n");
    expectError([&] { readTrcTrial(path, {}); }, {path + ":3", "Units", "'furlong'"});
}

TEST(TrcReader, ConflictingUnitsIsError) {
    TrialReadOptions options;
    options.unit = LengthUnit::Metre;
    options.unitSource = "--units";
    const std::string path = writeTrc(kTabTrc);
    expectError([&] { readTrcTrial(path, options); }, {path, "'mm'", "'m'", "--units"});
}

TEST(TrcReader, NumFramesMismatchIsError) {
    const std::string path = writeTrc(makeTrcHeader({"A"}, "mm", 3) + "1\t0\t1\t2\t3\n");
    expectError([&] { readTrcTrial(path, {}); }, {path, "NumFrames", "3 frames", "1 data rows"});
}

TEST(TrcReader, NumMarkersMismatchIsError) {
    std::string text = makeTrcHeader({"A", "B"}, "mm", 1) + "1\t0\t1\t2\t3\t4\t5\t6\n";
    text.replace(text.find("\t2\tmm"), 5, "\t3\tmm");
    const std::string path = writeTrc(text);
    expectError([&] { readTrcTrial(path, {}); }, {path + ":4", "NumMarkers"});
}

TEST(TrcReader, TruncatedHeaderIsError) {
    const std::string path = writeTrc("PathFileType\t4\t(X/Y/Z)\ttrial.trc\nDataRate\n");
    expectError([&] { readTrcTrial(path, {}); }, {path + ":3", "header"});
}

TEST(TrcReader, NotATrcFileIsError) {
    const std::string path = writeTrc("x,y,z\n1,2,3\n");
    expectError([&] { readTrcTrial(path, {}); }, {path + ":1", "PathFileType"});
}

TEST(TrcReader, MissingFileIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/absent.trc";
    expectError([&] { readTrcTrial(path, {}); }, {path, "cannot open"});
}

// ---- the rate and the order of time ----------------------------------------------

// A one-marker TRC whose header says DataRate `dataRate` and whose Time column
// holds `times` as written.
std::string writeTimedTrc(const std::string& dataRate, const std::vector<std::string>& times,
                          const std::string& name = "timed.trc") {
    std::string text =
        "PathFileType\t4\t(X/Y/Z)\ttimed.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n" +
        dataRate + "\t" + dataRate + "\t" + std::to_string(times.size()) +
        "\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\n";
    for (size_t f = 0; f < times.size(); ++f)
        text += std::to_string(f + 1) + "\t" + times[f] + "\t1\t2\t3\n";
    return writeTrc(text, name);
}

// Times f / rate_hz printed with `decimals` decimals, as a capture system exports them.
std::vector<std::string> printTimes(double rate_hz, int frames, int decimals) {
    std::vector<std::string> times;
    for (int f = 0; f < frames; ++f) {
        char text[32];
        std::snprintf(text, sizeof text, "%.*f", decimals, f / rate_hz);
        times.emplace_back(text);
    }
    return times;
}

TEST(TrcRate, ThreeDecimalTimesAtSixtyHertzGiveTheDeclaredSixty) {
    // Steps of 0.016 and 0.017 s: their median, 0.017, is 58.82 Hz; DataRate says 60.
    const std::vector<std::string> times = printTimes(60, 61, 3);
    ASSERT_EQ(times[1], "0.017");
    ASSERT_EQ(times[3], "0.050");
    const MarkerTrial trial = readTrcTrial(writeTimedTrc("60", times), {});
    EXPECT_EQ(trial.findSampleRate(), 60.0);
    EXPECT_EQ(trial.rateSource, "DataRate");
    EXPECT_EQ(trial.time_s[1], 0.017);  // the times themselves are kept as written
}

// The setup's <Input rate_hz> (TrialReadOptions::rate_hz), through readTrial.
std::string writeUndeclaredTrc(const std::vector<std::string>& times) {
    std::string text =
        "PathFileType\t4\t(X/Y/Z)\tbare.trc\nUnits\nmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\n";
    for (size_t f = 0; f < times.size(); ++f)
        text += std::to_string(f + 1) + "\t" + times[f] + "\t1\t2\t3\n";
    return writeTrc(text, "bare.trc");
}

TrialReadOptions withSetupRate(double rate_hz) {
    TrialReadOptions options;
    options.rate_hz = rate_hz;
    options.rateWhere = {"setup.xml", 4, "rate_hz", -1};
    return options;
}

TEST(SetupRate, StandsForTheRateOfAFileThatDeclaresNone) {
    // 3 decimals at 60 Hz: the time column alone gives 58.82 Hz.
    const std::string path = writeUndeclaredTrc(printTimes(60, 61, 3));
    ASSERT_NEAR(jointkin::readTrial(path, {}).findSampleRate(), 58.82, 0.01);
    const MarkerTrial trial = jointkin::readTrial(path, withSetupRate(60));
    EXPECT_EQ(trial.findSampleRate(), 60.0);
    EXPECT_EQ(trial.rateSource, "setup rate_hz");
}

TEST(SetupRate, ThatTheTimeColumnContradictsIsAnErrorNamingBoth) {
    const std::string path = writeUndeclaredTrc(printTimes(60, 61, 3));
    expectError([&] { jointkin::readTrial(path, withSetupRate(100)); },
                {"setup.xml:4", "rate_hz", "the setup gives", "bare.trc", "100 Hz", "58.8"});
}

TEST(SetupRate, AFileThatDeclaresAnotherRateIsAnErrorNamingBoth) {
    const std::string path = writeTimedTrc("60", printTimes(60, 61, 3));
    expectError([&] { jointkin::readTrial(path, withSetupRate(100)); },
                {"setup.xml:4", "gives 100 Hz", "timed.trc", "declares 60 Hz (DataRate)"});
    const MarkerTrial same = jointkin::readTrial(path, withSetupRate(60));
    EXPECT_EQ(same.findSampleRate(), 60.0);
    EXPECT_EQ(same.rateSource, "DataRate");
}

// Two frames, `step` seconds apart, under header lines 2 and 3 `names` and `values`.
MarkerTrial readTwoFrames(const std::string& names, const std::string& values,
                          const std::string& step) {
    return readTrcTrial(
        writeTrc("PathFileType\t4\t(X/Y/Z)\tt.trc\n" + names + "\n" + values +
                 "\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n2\t" + step + "\t1\t2\t3\n"),
        {});
}

TEST(TrcRate, CameraRateStandsInForAMissingDataRate) {
    const MarkerTrial trial = readTwoFrames("CameraRate\tUnits", "50\tmm", "0.02");
    EXPECT_EQ(trial.findSampleRate(), 50.0);
    EXPECT_EQ(trial.rateSource, "CameraRate");
}

TEST(TrcRate, WithoutARateInTheHeaderTheTimeColumnGivesIt) {
    const MarkerTrial trial = readTwoFrames("Units", "mm", "0.25");
    EXPECT_EQ(trial.findSampleRate(), 4.0);
    EXPECT_EQ(trial.rateSource, "time column");
}

TEST(TrcRate, ARateTheTimeColumnContradictsIsAnErrorNamingBoth) {
    // 50 Hz times under a header that says 100 Hz: two units of the last decimal a step.
    const std::string path = writeTimedTrc("100", printTimes(50, 20, 2));
    expectError([&] { readTrcTrial(path, {}); },
                {path + ":3", "DataRate", "declares 100 Hz", "steps by 0.02 s", "50 Hz"});
    // 60 Hz at 3 decimals steps 0.016 or 0.017 s, 59.94 Hz alike: within rounding.
    EXPECT_NO_THROW(readTrcTrial(writeTimedTrc("59.94", printTimes(60, 61, 3)), {}));
    // 6 decimals resolve 60 Hz from 50 Hz and from 59 Hz.
    const std::string fine = writeTimedTrc("59", printTimes(60, 61, 6));
    expectError([&] { readTrcTrial(fine, {}); },
                {fine, "declares 59 Hz", "steps by 0.016667 s", "resolution (1e-06 s)"});
}

TEST(TrcRate, ANonNumericOrNonPositiveRateIsAnError) {
    const std::string text = writeTimedTrc("fast", printTimes(100, 3, 2));
    expectError([&] { readTrcTrial(text, {}); }, {text + ":3", "DataRate", "'fast'"});
    const std::string zero = writeTimedTrc("0", printTimes(100, 3, 2));
    expectError([&] { readTrcTrial(zero, {}); }, {zero + ":3", "DataRate", "positive"});
}

TEST(TrcRate, SwappedFramesAreAnErrorNamingFileLineAndFrame) {
    // Lines 1-5 header, 6 blank; frame 2 (0-based) on line 9 goes back in time.
    const std::string path = writeTimedTrc("100", {"0.00", "0.02", "0.01", "0.03"});
    expectError([&] { readTrcTrial(path, {}); },
                {path + ":9", "column 2 (Time)", "time 0.01 s does not increase",
                 "(line 8 has 0.02 s)", "(frame 2)"});
    const std::string repeated = writeTimedTrc("100", {"0.00", "0.01", "0.01"});
    expectError([&] { readTrcTrial(repeated, {}); },
                {repeated + ":9", "time 0.01 s does not increase", "(frame 2)"});
}

TEST(TrialIo, DispatchesOnExtensionInAnyCase) {
    expectKneeValues(jointkin::readTrial(writeTrc(kTabTrc, "TRIAL.TRC"), {}));
}

TEST(TrialIo, UnsupportedExtensionIsError) {
    const std::string path = writeTrc(kTabTrc, "trial.txt");
    expectError([&] { jointkin::readTrial(path, {}); },
                {path, "'.txt'", ".c3d", ".csv", ".mat", ".trc"});
}

}  // namespace
