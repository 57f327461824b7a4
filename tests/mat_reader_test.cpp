// readMatTrial against files written here with matio directly (an independent
// writer), v5 and v7.3. MATLAB is column-major: an N x 3 marker variable holds
// the x column, then y, then z, which is also Eigen::MatrixXd's storage order.
#include <gtest/gtest.h>
#include <matio.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::test::expectError;

using jointkin::Error;
using jointkin::LengthUnit;
using jointkin::MarkerTrial;
using jointkin::readMatTrial;
using jointkin::TrialReadOptions;

const double kNan = std::numeric_limits<double>::quiet_NaN();

struct MatVariable {
    std::string name;
    Eigen::MatrixXd value;  // written as a rows x cols double
};

// A small non-double variable (int32 or char), to check that it is rejected
// or ignored by name.
struct OtherVariable {
    std::string name;
    matio_classes classType;
};

// Writes `variables`, then `units` as a char variable if given, then `others`
// to `path` with matio.
void writeMatFile(const std::string& path, mat_ft version,
                  const std::vector<MatVariable>& variables,
                  const std::optional<std::string>& units = std::nullopt,
                  const std::vector<OtherVariable>& others = {}) {
    mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
    ASSERT_NE(mat, nullptr) << "cannot create " << path;
    const auto write = [&](matvar_t* var, const std::string& name) {
        ASSERT_NE(var, nullptr) << name;
        EXPECT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0) << name;
        Mat_VarFree(var);
    };
    for (const MatVariable& v : variables) {
        size_t dims[2] = {static_cast<size_t>(v.value.rows()), static_cast<size_t>(v.value.cols())};
        Eigen::MatrixXd copy = v.value;  // matio wants a non-const pointer; it copies
        write(Mat_VarCreate(v.name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, copy.data(), 0),
              v.name);
    }
    if (units) {
        std::string text = *units;
        size_t dims[2] = {1, text.size()};
        write(Mat_VarCreate("units", MAT_C_CHAR, MAT_T_UINT8, 2, dims, text.data(), 0), "units");
    }
    for (const OtherVariable& v : others) {
        size_t dims[2] = {1, 2};
        std::int32_t ints[2] = {7, 8};
        char chars[2] = {'h', 'i'};
        write(v.classType == MAT_C_CHAR
                  ? Mat_VarCreate(v.name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, dims, chars, 0)
                  : Mat_VarCreate(v.name.c_str(), MAT_C_INT32, MAT_T_INT32, 2, dims, ints, 0),
              v.name);
    }
    Mat_Close(mat);
}

// Four frames of three markers in mm, written out of name order on purpose.
// T2 misses frame 2 (NaN); S1 sits exactly at the origin in frame 1.
std::vector<MatVariable> makeDynamicVariables() {
    Eigen::MatrixXd t1(4, 3), t2(4, 3), s1(4, 3), time(4, 1);
    t1 << 263.9885, 520.7175, 708.1314,  //
        264.5, 521.25, 707.125,          //
        265.0625, 522.0, 706.5,          //
        265.75, 522.875, 705.25;
    t2 << 328.6312, 452.4911, 675.8262,  //
        329.0, 453.0, 675.0,             //
        kNan, kNan, kNan,                //
        330.1, 454.2, 673.3;
    s1 << 270.4434, 522.7805, 322.9194,  //
        0.0, 0.0, 0.0,                   //
        271.5, 523.5, 321.5,             //
        272.25, 524.125, 320.75;
    time << 0.0, 0.01, 0.02, 0.03;
    return {{"T2", t2}, {"time", time}, {"T1", t1}, {"S1", s1}};
}

const Eigen::MatrixXd& findValue(const std::vector<MatVariable>& variables,
                                 const std::string& name) {
    for (const MatVariable& v : variables)
        if (v.name == name) return v.value;
    ADD_FAILURE() << "no variable " << name;
    return variables.front().value;
}

// Same bits, with NaN equal to NaN.
bool isSameNumber(double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || a == b;
}

void expectSameTrial(const MarkerTrial& a, const MarkerTrial& b) {
    ASSERT_EQ(a.labels, b.labels);
    ASSERT_EQ(a.time_s, b.time_s);
    EXPECT_EQ(a.fileUnit, b.fileUnit);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (size_t m = 0; m < a.positions.size(); ++m) {
        ASSERT_EQ(a.positions[m].cols(), b.positions[m].cols()) << a.labels[m];
        for (Eigen::Index f = 0; f < a.positions[m].cols(); ++f)
            for (Eigen::Index c = 0; c < 3; ++c)
                EXPECT_TRUE(isSameNumber(a.positions[m](c, f), b.positions[m](c, f)))
                    << a.labels[m] << " frame " << f << " coordinate " << c << ": "
                    << a.positions[m](c, f) << " vs " << b.positions[m](c, f);
    }
}

// Runs `read` and checks it throws jointkin::Error whose message holds every
// one of `parts`.
class MatReaderVersion : public ::testing::TestWithParam<mat_ft> {};

TEST_P(MatReaderVersion, ConvertsMillimetresToMetresExactly) {
    const std::string path = jointkin::test::makeTestDir() + "/dynamic.mat";
    const std::vector<MatVariable> variables = makeDynamicVariables();
    writeMatFile(path, GetParam(), variables, std::string("mm"));

    const MarkerTrial trial = readMatTrial(path, {});
    EXPECT_EQ(trial.sourceFile, path);
    EXPECT_EQ(trial.fileUnit, LengthUnit::Millimetre);
    EXPECT_EQ(trial.unitSource, "file");
    EXPECT_EQ(trial.time_s, (std::vector<double>{0.0, 0.01, 0.02, 0.03}));
    // Sorted by name, not in writing order.
    ASSERT_EQ(trial.labels, (std::vector<std::string>{"S1", "T1", "T2"}));
    for (int m = 0; m < trial.markerCount(); ++m) {
        const Eigen::MatrixXd& written = findValue(variables, trial.labels[m]);
        ASSERT_EQ(trial.positions[m].cols(), 4);
        for (Eigen::Index f = 0; f < 4; ++f)
            for (Eigen::Index c = 0; c < 3; ++c)
                EXPECT_TRUE(isSameNumber(trial.positions[m](c, f), written(f, c) * 1e-3))
                    << trial.labels[m] << " frame " << f << " coordinate " << c;
    }
}

TEST_P(MatReaderVersion, KeepsNanAndExactZeroSamples) {
    const std::string path = jointkin::test::makeTestDir() + "/dynamic.mat";
    writeMatFile(path, GetParam(), makeDynamicVariables(), std::string("mm"));
    const MarkerTrial trial = readMatTrial(path, {});
    const Eigen::Matrix3Xd& t2 = trial.positions[trial.findMarker("T2")];
    EXPECT_TRUE(t2.col(2).array().isNaN().all());
    EXPECT_FALSE(t2.col(1).array().isNaN().any());
    // Three exact zeros are a position, not a gap, in .mat files.
    const Eigen::Matrix3Xd& s1 = trial.positions[trial.findMarker("S1")];
    EXPECT_EQ(s1.col(1), Eigen::Vector3d::Zero());
}

TEST_P(MatReaderVersion, StaticOneByThreeGivesOneFrame) {
    const std::string path = jointkin::test::makeTestDir() + "/static.mat";
    Eigen::MatrixXd asis(1, 3), latKnee(1, 3);
    asis << 325.0862, 522.0791, 1027.1;
    latKnee << 293.3926, 495.8734, 499.9116;
    writeMatFile(path, GetParam(), {{"LAT_KNEE", latKnee}, {"ASIS", asis}}, std::string("mm"));

    const MarkerTrial trial = readMatTrial(path, {});
    EXPECT_EQ(trial.frameCount(), 1);
    EXPECT_EQ(trial.time_s, std::vector<double>{0.0});
    ASSERT_EQ(trial.labels, (std::vector<std::string>{"ASIS", "LAT_KNEE"}));
    EXPECT_EQ(trial.positions[0](2, 0), 1027.1 * 1e-3);
    EXPECT_EQ(trial.positions[1](0, 0), 293.3926 * 1e-3);
}

TEST_P(MatReaderVersion, UsesOptionUnitWhenFileHasNone) {
    const std::string path = jointkin::test::makeTestDir() + "/no_units.mat";
    const std::vector<MatVariable> variables = makeDynamicVariables();
    writeMatFile(path, GetParam(), variables);
    TrialReadOptions options;
    options.unit = LengthUnit::Centimetre;
    options.unitSource = "--units";
    const MarkerTrial trial = readMatTrial(path, options);
    EXPECT_EQ(trial.fileUnit, LengthUnit::Centimetre);
    EXPECT_EQ(trial.unitSource, "--units");
    EXPECT_EQ(trial.positions[trial.findMarker("T1")](1, 3), 522.875 * 1e-2);
}

TEST_P(MatReaderVersion, AgreeingOptionAndFileUnitIsFine) {
    const std::string path = jointkin::test::makeTestDir() + "/mm.mat";
    writeMatFile(path, GetParam(), makeDynamicVariables(), std::string("mm"));
    TrialReadOptions options;
    options.unit = LengthUnit::Millimetre;
    EXPECT_EQ(readMatTrial(path, options).unitSource, "file");
}

TEST_P(MatReaderVersion, IgnoresDoubleUnderscoreAndRateVariables) {
    const std::string path = jointkin::test::makeTestDir() + "/extra.mat";
    std::vector<MatVariable> variables = makeDynamicVariables();
    variables.push_back({"rate", Eigen::MatrixXd::Constant(1, 1, 100.0)});
    writeMatFile(path, GetParam(), variables, std::string("mm"), {{"__info", MAT_C_INT32}});
    EXPECT_EQ(readMatTrial(path, {}).labels, (std::vector<std::string>{"S1", "T1", "T2"}));
}

TEST_P(MatReaderVersion, MissingUnitsWithoutOptionIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/no_units.mat";
    writeMatFile(path, GetParam(), makeDynamicVariables());
    expectError([&] { readMatTrial(path, {}); }, {path, "declares no units", "--units"});
}

TEST_P(MatReaderVersion, ConflictingUnitsIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/mm.mat";
    writeMatFile(path, GetParam(), makeDynamicVariables(), std::string("mm"));
    TrialReadOptions options;
    options.unit = LengthUnit::Metre;
    options.unitSource = "setup";
    expectError([&] { readMatTrial(path, options); }, {path, "'mm'", "'m'", "setup"});
}

TEST_P(MatReaderVersion, ReadsUtf16UnitsAsMatlabWritesThem) {
    const std::string path = jointkin::test::makeTestDir() + "/utf16.mat";
    writeMatFile(path, GetParam(), makeDynamicVariables());
    mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDWR);
    ASSERT_NE(mat, nullptr);
    std::uint16_t text[2] = {'c', 'm'};
    size_t dims[2] = {1, 2};
    matvar_t* var = Mat_VarCreate("units", MAT_C_CHAR, MAT_T_UINT16, 2, dims, text, 0);
    ASSERT_NE(var, nullptr);
    EXPECT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(var);
    Mat_Close(mat);
    const MarkerTrial trial = readMatTrial(path, {});
    EXPECT_EQ(trial.fileUnit, LengthUnit::Centimetre);
    EXPECT_EQ(trial.positions[trial.findMarker("T1")](1, 3), 522.875 * 1e-2);
}

TEST_P(MatReaderVersion, UnknownUnitTextIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/inch.mat";
    writeMatFile(path, GetParam(), makeDynamicVariables(), std::string("inch"));
    expectError([&] { readMatTrial(path, {}); }, {path, "units", "'inch'"});
}

TEST_P(MatReaderVersion, MismatchedFrameCountNamesTheVariable) {
    const std::string path = jointkin::test::makeTestDir() + "/mismatch.mat";
    std::vector<MatVariable> variables = makeDynamicVariables();
    variables.push_back({"S2", Eigen::MatrixXd::Ones(3, 3)});
    writeMatFile(path, GetParam(), variables, std::string("mm"));
    expectError([&] { readMatTrial(path, {}); }, {path, "S2", "has 3 frames", "'S1' has 4"});
}

TEST_P(MatReaderVersion, TimeLengthMismatchIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/time.mat";
    std::vector<MatVariable> variables = makeDynamicVariables();
    for (MatVariable& v : variables)
        if (v.name == "time") v.value = Eigen::MatrixXd::Zero(1, 5);  // 1 x N is fine, 5 is not
    writeMatFile(path, GetParam(), variables, std::string("mm"));
    expectError([&] { readMatTrial(path, {}); }, {path, "time", "5 samples"});
}

TEST_P(MatReaderVersion, MissingTimeForSeveralFramesIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/no_time.mat";
    std::vector<MatVariable> variables = makeDynamicVariables();
    variables.erase(variables.begin() + 1);  // "time"
    writeMatFile(path, GetParam(), variables, std::string("mm"));
    expectError([&] { readMatTrial(path, {}); }, {path, "time", "4 frames"});
}

TEST_P(MatReaderVersion, NonMarkerVariablesAreErrorsNamingEachOne) {
    const std::string path = jointkin::test::makeTestDir() + "/force.mat";
    std::vector<MatVariable> variables = makeDynamicVariables();
    variables.push_back({"Force", Eigen::MatrixXd::Zero(4, 4)});
    writeMatFile(path, GetParam(), variables, std::string("mm"), {{"subject", MAT_C_CHAR}});
    expectError([&] { readMatTrial(path, {}); }, {path, "Force", "4x4 double", "subject", "char"});
}

INSTANTIATE_TEST_SUITE_P(Versions, MatReaderVersion, ::testing::Values(MAT_FT_MAT5, MAT_FT_MAT73),
                         [](const ::testing::TestParamInfo<mat_ft>& param) {
                             return param.param == MAT_FT_MAT5 ? "v5" : "v73";
                         });

TEST(MatReader, V5AndV73GiveIdenticalNumbers) {
    const std::string dir = jointkin::test::makeTestDir();
    writeMatFile(dir + "/v5.mat", MAT_FT_MAT5, makeDynamicVariables(), std::string("mm"));
    writeMatFile(dir + "/v73.mat", MAT_FT_MAT73, makeDynamicVariables(), std::string("mm"));
    expectSameTrial(readMatTrial(dir + "/v5.mat", {}), readMatTrial(dir + "/v73.mat", {}));
}

TEST(MatReader, NonMatFileIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/text.mat";
    jointkin::test::writeTextFile(path, "this is not a MAT file\n1 2 3\n");
    expectError([&] { readMatTrial(path, {}); }, {path, "not a MAT file"});
}

TEST(MatReader, MissingFileIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/absent.mat";
    expectError([&] { readMatTrial(path, {}); }, {path});
}

TEST(MatReader, MatAndTrcOfTheSameDataReadIdentically) {
    const std::string dir = jointkin::test::makeTestDir();
    writeMatFile(dir + "/trial.MAT", MAT_FT_MAT5, makeDynamicVariables(), std::string("mm"));
    // The same numbers typed by hand, markers in name order as the .mat reader
    // sorts them; the NaN sample of T2 is a blank cell.
    jointkin::test::writeTextFile(
        dir + "/trial.trc",
        "PathFileType\t4\t(X/Y/Z)\ttrial.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
        "OrigNumFrames\n"
        "100\t100\t4\t3\tmm\t100\t1\t4\n"
        "Frame#\tTime\tS1\t\t\tT1\t\t\tT2\t\t\n"
        "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n"
        "\n"
        "1\t0\t270.4434\t522.7805\t322.9194\t263.9885\t520.7175\t708.1314\t328.6312\t452.4911\t"
        "675.8262\n"
        "2\t0.01\t0\t0\t0\t264.5\t521.25\t707.125\t329.0\t453.0\t675.0\n"
        "3\t0.02\t271.5\t523.5\t321.5\t265.0625\t522.0\t706.5\t\t\t\n"
        "4\t0.03\t272.25\t524.125\t320.75\t265.75\t522.875\t705.25\t330.1\t454.2\t673.3\n");
    // Through readTrial: the extension picks the reader, in any case.
    expectSameTrial(jointkin::readTrial(dir + "/trial.MAT", {}),
                    jointkin::readTrial(dir + "/trial.trc", {}));
}

// Found by the fuzzer: a corrupt element made matio allocate 3.6 GB. Now an
// Error naming the element, before matio sees the file.
TEST(MatReaderDamage, CorruptElementSizeIsAnErrorNotAnAllocation) {
    const std::string path = jointkin::test::sourcePath("tests/data/fuzz_mat_oom.mat");
    expectError([&] { jointkin::readMatTrial(path, {}); },
                {path, "data element at byte", "corrupt"});
}

}  // namespace
