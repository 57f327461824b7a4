// writeTrialCsv (formats/csv_writer.cpp): the wide CSV export and its round
// trip through readCsvTrial.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::test::expectError;

using jointkin::LengthUnit;
using jointkin::MarkerTrial;
using jointkin::TrialReadOptions;
namespace test = jointkin::test;

using jointkin::test::kNaN;

// ---- CSV export ------------------------------------------------------------------------

TEST(WriteTrialCsv, RoundTripsExactlyThroughReadCsvTrial) {
    MarkerTrial trial = test::readExampleTrial("examples/jump_dynamic.mat");
    const int t1 = trial.findMarker("T1");
    ASSERT_GE(t1, 0);
    trial.positions[t1].col(3).setConstant(kNaN);
    trial.positions[t1].middleCols(100, 7).setConstant(kNaN);
    trial.labels.back() += ", \"lateral\"";  // quoted in the header
    const std::string path = test::makeTestDir() + "/jump.csv";
    jointkin::writeTrialCsv(trial, path);
    TrialReadOptions mm;
    mm.unit = LengthUnit::Millimetre;
    const MarkerTrial back = jointkin::readCsvTrial(path, mm);
    test::expectSameTrial(trial, back);

    const std::string text = test::readTextFile(path);
    std::string header = "time";
    for (int m = 0; m + 1 < trial.markerCount(); ++m)
        for (const char* axis : {"_X", "_Y", "_Z"}) header += "," + trial.labels[m] + axis;
    header += ",\"T3, \"\"lateral\"\"_X\",\"T3, \"\"lateral\"\"_Y\",\"T3, \"\"lateral\"\"_Z\"";
    EXPECT_EQ(text.substr(0, text.find('\n')), header);
    // Frame 3: time with 17 digits, T1 (the 4th marker) as three empty fields.
    const size_t row = text.find("\n0.029999999999999999,");
    ASSERT_NE(row, std::string::npos);
    const std::string line = text.substr(row + 1, text.find('\n', row + 1) - row - 1);
    size_t fieldStart = 0;
    std::vector<std::string> fields;
    while (true) {
        const size_t comma = line.find(',', fieldStart);
        fields.push_back(line.substr(fieldStart, comma - fieldStart));
        if (comma == std::string::npos) break;
        fieldStart = comma + 1;
    }
    ASSERT_EQ(fields.size(), 19u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(fields[1 + 3 * t1 + c], "") << c;
    EXPECT_NE(fields[1], "");
}

TEST(WriteTrialCsv, RandomMillimetreValuesRoundTripExactly) {
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> coordinate_mm(-3000, 3000);
    Eigen::Matrix3Xd p(3, 500);
    for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = coordinate_mm(rng) * 1e-3;
    const MarkerTrial trial = test::makeMarkerTrial({"M"}, {p});
    const std::string path = test::makeTestDir() + "/random.csv";
    jointkin::writeTrialCsv(trial, path);
    TrialReadOptions mm;
    mm.unit = LengthUnit::Millimetre;
    test::expectSameTrial(trial, jointkin::readCsvTrial(path, mm));
}

TEST(WriteTrialCsv, AnyMetreValueComesBackWithinOneUlp) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> coordinate_m(-3, 3);
    Eigen::Matrix3Xd p(3, 2000);
    for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = coordinate_m(rng);
    const std::string path = test::makeTestDir() + "/metres.csv";
    jointkin::writeTrialCsv(test::makeMarkerTrial({"M"}, {p}), path);
    TrialReadOptions mm;
    mm.unit = LengthUnit::Millimetre;
    const Eigen::Matrix3Xd back = jointkin::readCsvTrial(path, mm).positions[0];
    for (Eigen::Index k = 0; k < p.size(); ++k)
        EXPECT_LE(std::abs(back(k) - p(k)), std::nextafter(std::abs(p(k)), 10.0) - std::abs(p(k)))
            << k;
}

TEST(WriteTrialCsv, UnwritablePathNamesIt) {
    const std::string path = test::makeTestDir() + "/no/such/folder/out.csv";
    expectError(
        [&] { jointkin::writeTrialCsv(test::readExampleTrial("examples/static_trial.mat"), path); },
        {path, "cannot write"});
}

}  // namespace
