// readCsvTrial on wide CSV text written by hand here, and readTrial's dispatch.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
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
using jointkin::readCsvTrial;
using jointkin::TrialReadOptions;

// Writes `text` to <test dir>/<name> and returns the path.
std::string writeCsv(const std::string& text, const std::string& name = "trial.csv") {
    const std::string path = jointkin::test::makeTestDir() + "/" + name;
    jointkin::test::writeTextFile(path, text);
    return path;
}

TrialReadOptions makeOptions(LengthUnit unit) {
    TrialReadOptions options;
    options.unit = unit;
    options.unitSource = "--units";
    return options;
}

// Reads `text` as mm and expects an Error naming the file, `line` and `parts`.
void expectCsvError(const std::string& text, int line, std::vector<std::string> parts) {
    const std::string path = writeCsv(text);
    parts.push_back(path + ":" + std::to_string(line) + ": ");
    expectError([&] { readCsvTrial(path, makeOptions(LengthUnit::Millimetre)); }, parts);
}

const double kLatKnee_mm[3][3] = {
    {293.3926, 495.8734, 499.9116}, {294.5, 496.25, 498.125}, {295, 497, 497}};
const double kMedKnee_mm[3][3] = {
    {406.9175, 495.8, 486.6986}, {407.0, 496.0, 486.5}, {408.0625, 497.5, -150}};

const std::string kKneeCsv =
    "time,LAT_KNEE_X,LAT_KNEE_Y,LAT_KNEE_Z,MED_KNEE_X,MED_KNEE_Y,MED_KNEE_Z\n"
    "0.000,293.3926,495.8734,499.9116,406.9175,495.8,486.6986\n"
    "0.010,294.5,496.25,498.125,407.0,496.0,486.5\n"
    "0.020,295,497,497,408.0625,497.5,-1.5e2\n";

void expectKneeValues(const MarkerTrial& trial, double metresPerUnit) {
    ASSERT_EQ(trial.labels, (std::vector<std::string>{"LAT_KNEE", "MED_KNEE"}));
    EXPECT_EQ(trial.time_s, (std::vector<double>{0.0, 0.01, 0.02}));
    for (int f = 0; f < 3; ++f)
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(trial.positions[0](c, f), kLatKnee_mm[f][c] * metresPerUnit) << f << c;
            EXPECT_EQ(trial.positions[1](c, f), kMedKnee_mm[f][c] * metresPerUnit) << f << c;
        }
}

TEST(CsvReader, ReadsMillimetresIntoMetres) {
    const std::string path = writeCsv(kKneeCsv);
    const MarkerTrial trial = readCsvTrial(path, makeOptions(LengthUnit::Millimetre));
    EXPECT_EQ(trial.sourceFile, path);
    EXPECT_EQ(trial.fileUnit, LengthUnit::Millimetre);
    EXPECT_EQ(trial.unitSource, "--units");
    expectKneeValues(trial, 1e-3);
}

TEST(CsvReader, UnitComesFromTheOptions) {
    const std::string path = writeCsv(kKneeCsv);
    const MarkerTrial trial = readCsvTrial(path, makeOptions(LengthUnit::Metre));
    EXPECT_EQ(trial.fileUnit, LengthUnit::Metre);
    expectKneeValues(trial, 1.0);
    EXPECT_EQ(readCsvTrial(path, makeOptions(LengthUnit::Centimetre)).positions[1](2, 2), -1.5);
}

TEST(CsvReader, WithoutAUnitIsAnErrorNamingTheFileAndTheOption) {
    const std::string path = writeCsv(kKneeCsv);
    expectError([&] { readCsvTrial(path, TrialReadOptions{}); },
                {path + ":1: ", "declares no units", "--units"});
}

TEST(CsvReader, BomCrlfBlanksQuotesAndLowerCaseSuffixes) {
    // Columns out of order, a quoted header, CRLF line ends, blanks round the
    // fields, blank lines (also at the end).
    const std::string text =
        "\xEF\xBB\xBF"
        "\"time\", LAT_KNEE_x ,LAT_KNEE_y,LAT_KNEE_z,MED_KNEE_Z,MED_KNEE_Y,\"MED_KNEE_X\"\r\n"
        "0.000, 293.3926,495.8734,499.9116,486.6986,495.8,406.9175\r\n"
        "\r\n"
        "+0.010,294.5,496.25,498.125,486.5,496.0,407.0\r\n"
        "0.020,295,497,497,-1.5e2,497.5,408.0625\r\n"
        "\r\n";
    const MarkerTrial trial = readCsvTrial(writeCsv(text), makeOptions(LengthUnit::Millimetre));
    expectKneeValues(trial, 1e-3);
}

TEST(CsvReader, BlankAndNanFieldsMakeTheWholeSampleMissing) {
    const std::string text =
        "time,A_X,A_Y,A_Z,B_X,B_Y,B_Z\n"
        "0,1,2,3,4,5,6\n"
        "1,,2,3,4,NaN,6\n"
        "2,1,2,3,nan,-nan,\n"
        "3,0,0,0,4,5,6\n";
    const MarkerTrial trial = readCsvTrial(writeCsv(text), makeOptions(LengthUnit::Metre));
    ASSERT_EQ(trial.frameCount(), 4);
    EXPECT_EQ(trial.positions[0].col(0), Eigen::Vector3d(1, 2, 3));
    EXPECT_TRUE(trial.positions[0].col(1).array().isNaN().all());
    EXPECT_TRUE(trial.positions[1].col(1).array().isNaN().all());
    EXPECT_EQ(trial.positions[0].col(2), Eigen::Vector3d(1, 2, 3));
    EXPECT_TRUE(trial.positions[1].col(2).array().isNaN().all());
    EXPECT_EQ(trial.positions[0].col(3), Eigen::Vector3d(0, 0, 0));  // zero is a position
    EXPECT_EQ(trial.positions[1].col(3), Eigen::Vector3d(4, 5, 6));
}

TEST(CsvReader, MarkerNamesMayHoldUnderscoresCommasAndSpaces) {
    const std::string text =
        "time,R_ASIS_X,R_ASIS_Y,R_ASIS_Z,\"knee, lat_X\",\"knee, lat_Y\",\"knee, lat_Z\","
        "\"say \"\"hi\"\"_X\",\"say \"\"hi\"\"_Y\",\"say \"\"hi\"\"_Z\"\n"
        "0,1,2,3,4,5,6,7,8,9\n";
    const MarkerTrial trial = readCsvTrial(writeCsv(text), makeOptions(LengthUnit::Metre));
    EXPECT_EQ(trial.labels, (std::vector<std::string>{"R_ASIS", "knee, lat", "say \"hi\""}));
    EXPECT_EQ(trial.positions[2].col(0), Eigen::Vector3d(7, 8, 9));
}

TEST(CsvReader, ReadTrialDispatchesCsvInAnyCase) {
    const std::string path = writeCsv(kKneeCsv, "TRIAL.CSV");
    expectKneeValues(jointkin::readTrial(path, makeOptions(LengthUnit::Millimetre)), 1e-3);
}

// ---- one test per error ----------------------------------------------------

TEST(CsvReaderErrors, MissingFileNamesIt) {
    const std::string path = jointkin::test::makeTestDir() + "/absent.csv";
    expectError([&] { readCsvTrial(path, makeOptions(LengthUnit::Millimetre)); },
                {path, "cannot open"});
}

TEST(CsvReaderErrors, EmptyFileWantsAHeader) {
    expectCsvError("", 1, {"header", "time,<marker>_X"});
}

TEST(CsvReaderErrors, MarkerWithAMissingAxisColumn) {
    expectCsvError("time,T1_X,T1_Y,T2_X,T2_Y,T2_Z\n0,1,2,3,4,5\n", 1,
                   {"T1_Z", "marker 'T1' has no Z column"});
}

TEST(CsvReaderErrors, ColumnThatIsNeitherTimeNorACoordinate) {
    expectCsvError("time,T1_X,T1_Y,T1_Z,Frame\n0,1,2,3,1\n", 1,
                   {"column 5 (Frame)", "neither 'time' nor <marker>_X"});
}

TEST(CsvReaderErrors, HeaderProblemsAreAllReportedAtOnce) {
    const std::string path = writeCsv("time,T1_X,T1_W,T1_Y,_X,T2_Y,T1_x\n0,1,2,3,4,5,6\n");
    expectError([&] { readCsvTrial(path, makeOptions(LengthUnit::Millimetre)); },
                {"problems", path + ":1: column 3 (T1_W)", path + ":1: column 5 (_X)",
                 path + ":1: column 7 (T1_x): the same coordinate as column 2 (T1_X)",
                 path + ":1: T1_Z: marker 'T1' has no Z column",
                 path + ":1: T2_X: marker 'T2' has no X column"});
}

TEST(CsvReaderErrors, EmptyColumnName) {
    expectCsvError("time,T1_X,T1_Y,T1_Z,\n0,1,2,3,\n", 1, {"column 5", "no name"});
}

TEST(CsvReaderErrors, MissingTimeColumn) {
    expectCsvError("T1_X,T1_Y,T1_Z\n1,2,3\n", 1, {"time", "no 'time' column"});
}

TEST(CsvReaderErrors, SecondTimeColumn) {
    expectCsvError("time,T1_X,T1_Y,T1_Z,Time\n0,1,2,3,0\n", 1,
                   {"column 5 (Time)", "second time column"});
}

TEST(CsvReaderErrors, NoMarkerColumns) {
    expectCsvError("time\n0\n", 1, {"names no marker"});
}

TEST(CsvReaderErrors, NonNumericFieldNamesLineAndColumn) {
    expectCsvError("time,T1_X,T1_Y,T1_Z\n0,1,2,3\n\n0.01,1,2mm,3\n", 4,
                   {"column 3 (T1_Y)", "expected a number, blank or NaN, got '2mm'"});
}

TEST(CsvReaderErrors, InfinityIsNotANumber) {
    expectCsvError("time,T1_X,T1_Y,T1_Z\n0,1,inf,3\n", 2, {"column 3 (T1_Y)", "'inf'"});
}

TEST(CsvReaderErrors, NonNumericTime) {
    expectCsvError("time,T1_X,T1_Y,T1_Z\n0,1,2,3\nabc,1,2,3\n", 3,
                   {"column 1 (time)", "expected the time in seconds, got 'abc'"});
}

TEST(CsvReaderErrors, BlankTime) {
    expectCsvError("T1_X,time,T1_Y,T1_Z\n1,,2,3\n", 2, {"column 2 (time)", "got ''"});
}

TEST(CsvReaderErrors, RowWithTooManyFields) {
    expectCsvError("time,T1_X,T1_Y,T1_Z\n0,1,2,3\n0.01,1,2,3,4\n", 3,
                   {"column 5", "the row has 5 fields, the header has 4 columns"});
}

TEST(CsvReaderErrors, RowWithTooFewFields) {
    expectCsvError("time,T1_X,T1_Y,T1_Z\n0,1,2,3\n0.01,1,2\n", 3,
                   {"column 4 (T1_Z)", "the row has 3 fields, the header has 4 columns"});
}

TEST(CsvReaderErrors, TimeThatDoesNotIncrease) {
    expectCsvError("time,T1_X,T1_Y,T1_Z\n0,1,2,3\n0.01,1,2,3\n\n0.010,1,2,3\n", 5,
                   {"column 1 (time)", "time 0.010 s does not increase (line 3 has 0.01 s)"});
    expectCsvError("time,T1_X,T1_Y,T1_Z\n0,1,2,3\n-0.01,1,2,3\n", 3, {"does not increase"});
}

TEST(CsvReaderErrors, UnclosedQuote) {
    expectCsvError("time,\"T1_X,T1_Y,T1_Z\n0,1,2,3\n", 1, {"column 2", "never closed"});
}

TEST(CsvReaderErrors, HeaderOnly) {
    const std::string path = writeCsv("time,T1_X,T1_Y,T1_Z\n\n");
    expectError([&] { readCsvTrial(path, makeOptions(LengthUnit::Millimetre)); },
                {path, "no data rows"});
}

}  // namespace
