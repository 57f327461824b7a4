// readMatTrial against files written here with matio directly (an independent
// writer), v5 and v7.3. MATLAB is column-major: an N x 3 marker variable holds
// the x column, then y, then z, which is also Eigen::MatrixXd's storage order.
#include <gtest/gtest.h>

#include <matio.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "formats/mat_v5_reader.h"
#include "jointkin/error.h"
#include "jointkin/mat_mapped_trial.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::test::expectError;

using jointkin::Error;
using jointkin::LengthUnit;
using jointkin::MarkerTrial;
using jointkin::readMatTrial;
using jointkin::TrialReadOptions;

using jointkin::test::kNaN;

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

// A MAT-file format as matio writes it: version and (for v5) compression.
struct MatFormat {
    mat_ft version;
    matio_compression compression;
};
const MatFormat kV5{MAT_FT_MAT5, MAT_COMPRESSION_NONE};
const MatFormat kV5Zlib{MAT_FT_MAT5, MAT_COMPRESSION_ZLIB};
const MatFormat kV73{MAT_FT_MAT73, MAT_COMPRESSION_NONE};

// Writes `variables`, then `units` as a char variable if given, then `others`
// to `path` with matio.
void writeMatFile(const std::string& path, const MatFormat& format,
                  const std::vector<MatVariable>& variables,
                  const std::optional<std::string>& units = std::nullopt,
                  const std::vector<OtherVariable>& others = {}) {
    mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, format.version);
    ASSERT_NE(mat, nullptr) << "cannot create " << path;
    const auto write = [&](matvar_t* var, const std::string& name) {
        ASSERT_NE(var, nullptr) << name;
        EXPECT_EQ(Mat_VarWrite(mat, var, format.compression), 0) << name;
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
        kNaN, kNaN, kNaN,                //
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
class MatReaderVersion : public ::testing::TestWithParam<MatFormat> {};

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

TEST_P(MatReaderVersion, DoubleUnderscoreAndRateVariablesAreNotMarkers) {
    const std::string path = jointkin::test::makeTestDir() + "/extra.mat";
    std::vector<MatVariable> variables = makeDynamicVariables();
    variables.push_back({"rate", Eigen::MatrixXd::Constant(1, 1, 100.0)});
    writeMatFile(path, GetParam(), variables, std::string("mm"), {{"__info", MAT_C_INT32}});
    EXPECT_EQ(readMatTrial(path, {}).labels, (std::vector<std::string>{"S1", "T1", "T2"}));
}

TEST_P(MatReaderVersion, AnyOtherVariableIsAnErrorNamingIt) {
    const std::string path = jointkin::test::makeTestDir() + "/weight.mat";
    std::vector<MatVariable> variables = makeDynamicVariables();
    variables.push_back({"weight", Eigen::MatrixXd::Constant(1, 1, 70.0)});
    writeMatFile(path, GetParam(), variables, std::string("mm"));
    expectError([&] { readMatTrial(path, {}); }, {path, "weight", "is not a marker", "1x1 double"});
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
    EXPECT_EQ(Mat_VarWrite(mat, var, GetParam().compression), 0);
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

// The four frames of makeDynamicVariables() (time steps 0.01 s) with `rate`
// as a variable, written to <test dir>/<name>.
std::string writeWithRate(const std::string& name, const MatFormat& format,
                          const Eigen::MatrixXd& rate) {
    const std::string path = jointkin::test::makeTestDir() + "/" + name;
    std::vector<MatVariable> variables = makeDynamicVariables();
    variables.push_back({"rate", rate});
    writeMatFile(path, format, variables, std::string("mm"));
    return path;
}

TEST_P(MatReaderVersion, RateVariableGivesTheRate) {
    const std::string path =
        writeWithRate("rate.mat", GetParam(), Eigen::MatrixXd::Constant(1, 1, 100.0));
    const MarkerTrial trial = readMatTrial(path, {});
    EXPECT_EQ(trial.findSampleRate(), 100.0);
    EXPECT_EQ(trial.rateSource, "rate variable");
    // Without it, the time steps give the rate.
    writeMatFile(path, GetParam(), makeDynamicVariables(), std::string("mm"));
    EXPECT_EQ(readMatTrial(path, {}).rateSource, "time column");
}

TEST_P(MatReaderVersion, RateVariableThatTheTimeContradictsIsAnErrorNamingBoth) {
    const std::string path =
        writeWithRate("rate50.mat", GetParam(), Eigen::MatrixXd::Constant(1, 1, 50.0));
    expectError([&] { readMatTrial(path, {}); },
                {path, "rate: ", "declares 50 Hz", "steps by 0.01 s", "100 Hz"});
}

TEST_P(MatReaderVersion, RateVariableMustBeADoubleScalar) {
    const std::string path =
        writeWithRate("rate2.mat", GetParam(), Eigen::MatrixXd::Constant(1, 2, 100.0));
    expectError([&] { readMatTrial(path, {}); }, {path, "rate", "double scalar", "1x2 double"});
}

TEST_P(MatReaderVersion, SwappedFramesAreAnErrorNamingFileAndFrame) {
    const std::string path = jointkin::test::makeTestDir() + "/swapped.mat";
    std::vector<MatVariable> variables = makeDynamicVariables();
    for (MatVariable& v : variables)
        if (v.name == "time") v.value << 0.0, 0.02, 0.01, 0.03;
    writeMatFile(path, GetParam(), variables, std::string("mm"));
    expectError([&] { readMatTrial(path, {}); },
                {path, "time: time 0.01 s does not increase (frame 1 has 0.02 s)", "(frame 2)"});
}

INSTANTIATE_TEST_SUITE_P(Versions, MatReaderVersion, ::testing::Values(kV5, kV5Zlib, kV73),
                         [](const ::testing::TestParamInfo<MatFormat>& param) {
                             if (param.param.version == MAT_FT_MAT73) return "v73";
                             return param.param.compression == MAT_COMPRESSION_ZLIB ? "v5_zlib"
                                                                                    : "v5";
                         });

TEST(MatReader, V5CompressedV5AndV73GiveIdenticalNumbers) {
    const std::string dir = jointkin::test::makeTestDir();
    writeMatFile(dir + "/v5.mat", kV5, makeDynamicVariables(), std::string("mm"));
    writeMatFile(dir + "/v5_zlib.mat", kV5Zlib, makeDynamicVariables(), std::string("mm"));
    writeMatFile(dir + "/v73.mat", kV73, makeDynamicVariables(), std::string("mm"));
    expectSameTrial(readMatTrial(dir + "/v5.mat", {}), readMatTrial(dir + "/v73.mat", {}));
    expectSameTrial(readMatTrial(dir + "/v5.mat", {}), readMatTrial(dir + "/v5_zlib.mat", {}));
}

TEST(MatReader, ALongTrialReadOnTwoThreadsEqualsTheWrittenValues) {
    // 6 markers x 240 k frames (35 MB) passes the size from which the markers
    // of an uncompressed v5 file are read on several threads; gaps (NaN) in
    // some samples, one coordinate only, must become whole-sample NaN.
    const std::string dir = jointkin::test::makeTestDir();
    constexpr Eigen::Index kFrames = 240000;
    std::vector<MatVariable> variables;
    Eigen::MatrixXd time(kFrames, 1);
    for (Eigen::Index f = 0; f < kFrames; ++f) time(f, 0) = 0.01 * static_cast<double>(f);
    variables.push_back({"time", time});
    for (int m = 0; m < 6; ++m) {
        Eigen::MatrixXd p(kFrames, 3);
        for (Eigen::Index f = 0; f < kFrames; ++f)
            for (int c = 0; c < 3; ++c)
                p(f, c) = 100.0 * m + 10.0 * c + 1e-3 * static_cast<double>(f % 9973);
        p(1000 + m, m % 3) = jointkin::test::kNaN;
        variables.push_back({"M" + std::to_string(m), p});
    }
    writeMatFile(dir + "/long.mat", kV5, variables, std::string("mm"));
    jointkin::TrialReadOptions two;
    two.threads = 2;
    const MarkerTrial one = readMatTrial(dir + "/long.mat", {});
    const MarkerTrial parallel = readMatTrial(dir + "/long.mat", two);
    expectSameTrial(one, parallel);
    ASSERT_EQ(parallel.markerCount(), 6);
    for (int m = 0; m < 6; ++m) {
        const Eigen::Matrix3Xd& p =
            parallel.positions[parallel.findMarker("M" + std::to_string(m))];
        const Eigen::MatrixXd& written = variables[1 + m].value;
        // Every frame: the file is mapped and read a piece at a time.
        Eigen::Index wrong = 0;
        for (Eigen::Index f = 0; f < kFrames; ++f)
            for (int c = 0; c < 3; ++c)
                wrong += f == 1000 + m ? !std::isnan(p(c, f)) : p(c, f) != written(f, c) * 0.001;
        EXPECT_EQ(wrong, 0) << "M" << m;
        EXPECT_TRUE(std::isnan(p(0, 1000 + m)) && std::isnan(p(2, 1000 + m))) << "M" << m;
    }
}

// A plain v5 file (uncompressed, doubles as miDOUBLE, ASCII units) is read
// from the bytes MappedFile holds, not through matio: it still reads after
// the file is gone, and gives matio's trial to the bit. Small files are read
// into a buffer, large ones mapped (480 k frames: read on two threads); both
// with 8- and 16-bit units and a rate variable.
TEST(MatReaderInMemory, APlainFileReadsFromItsBytesAsMatioReadsIt) {
    const std::string dir = jointkin::test::makeTestDir();
    for (const Eigen::Index frames : {Eigen::Index(4), Eigen::Index(480000)}) {
        for (const bool utf16 : {false, true}) {
            std::vector<MatVariable> variables;
            Eigen::MatrixXd time(frames, 1), rate(1, 1);
            rate << 100.0;
            for (Eigen::Index f = 0; f < frames; ++f) time(f, 0) = 0.01 * static_cast<double>(f);
            variables.push_back({"time", time});
            variables.push_back({"rate", rate});
            for (int m = 0; m < 3; ++m) {
                Eigen::MatrixXd p(frames, 3);
                for (Eigen::Index f = 0; f < frames; ++f)
                    for (int c = 0; c < 3; ++c)
                        p(f, c) = 100.0 * (2 - m) + 10.0 * c + 1e-3 * static_cast<double>(f % 997);
                p(frames / 2, m) = kNaN;
                variables.push_back({"M" + std::to_string(2 - m), p});
            }
            const std::string path = dir + "/plain.mat";
            std::remove(path.c_str());
            writeMatFile(path, kV5, variables,
                         utf16 ? std::nullopt : std::optional<std::string>("mm"));
            if (utf16) {
                mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDWR);
                ASSERT_NE(mat, nullptr);
                std::uint16_t text[2] = {'m', 'm'};
                size_t dims[2] = {1, 2};
                matvar_t* var = Mat_VarCreate("units", MAT_C_CHAR, MAT_T_UINT16, 2, dims, text, 0);
                EXPECT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
                Mat_VarFree(var);
                Mat_Close(mat);
            }
            jointkin::TrialReadOptions options;
            options.threads = 2;
            const MarkerTrial byMatio = jointkin::readMatV5Trial(path, options, true);
            const std::shared_ptr<const jointkin::MappedFile> file =
                jointkin::MappedFile::open(path);
            ASSERT_NE(file, nullptr);
            EXPECT_EQ(file->isMapped(), frames > 4) << frames;
            ASSERT_EQ(std::remove(path.c_str()), 0);
            const MarkerTrial fromBytes =
                jointkin::readMatV5Trial(path, options, true, {}, file.get());
            SCOPED_TRACE(std::to_string(frames) + " frames, utf16 " + std::to_string(utf16));
            expectSameTrial(byMatio, fromBytes);
            EXPECT_EQ(fromBytes.rate_hz, 100.0);
            EXPECT_EQ(fromBytes.fileUnit, LengthUnit::Millimetre);
            EXPECT_EQ(fromBytes.positions[0](1, 3), findValue(variables, "M0")(3, 1) * 0.001);
            EXPECT_TRUE(std::isnan(fromBytes.positions[2](0, frames / 2)));
        }
    }
}

TEST(MatReader, EveryFrameAcrossTheReadPiecesEqualsTheWrittenValues) {
    // An uncompressed marker is read in pieces of frames (x, y and z side by
    // side); NaN samples at the edges of pieces and at the end, in one
    // coordinate each, must become whole-sample NaN, every other value the
    // written one in metres. The compressed file is read whole: the same.
    const std::string dir = jointkin::test::makeTestDir();
    constexpr Eigen::Index kFrames = 20011;
    const std::vector<std::pair<Eigen::Index, int>> gaps = {
        {0, 1}, {8191, 2}, {8192, 0}, {16383, 1}, {16384, 2}, {kFrames - 1, 0}};
    std::vector<MatVariable> variables;
    Eigen::MatrixXd time(kFrames, 1), p(kFrames, 3);
    for (Eigen::Index f = 0; f < kFrames; ++f) {
        time(f, 0) = 0.01 * static_cast<double>(f);
        for (int c = 0; c < 3; ++c) p(f, c) = 10.0 * c - 1e-3 * static_cast<double>(f % 7919);
    }
    for (const auto& [f, c] : gaps) p(f, c) = jointkin::test::kNaN;
    variables.push_back({"time", time});
    variables.push_back({"M", p});
    for (const MatFormat& format : {kV5, kV5Zlib}) {
        writeMatFile(dir + "/pieces.mat", format, variables, std::string("mm"));
        const MarkerTrial trial = readMatTrial(dir + "/pieces.mat", {});
        const Eigen::Matrix3Xd& got = trial.positions[trial.findMarker("M")];
        ASSERT_EQ(got.cols(), kFrames);
        for (Eigen::Index f = 0; f < kFrames; ++f) {
            const bool gap =
                std::any_of(gaps.begin(), gaps.end(), [&](const auto& g) { return g.first == f; });
            for (int c = 0; c < 3; ++c) {
                if (gap) {
                    EXPECT_TRUE(std::isnan(got(c, f))) << "frame " << f;
                } else {
                    EXPECT_EQ(got(c, f), p(f, c) * 0.001) << "frame " << f << " coordinate " << c;
                }
            }
        }
    }
}

TEST(MatReader, NonMatFileIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/text.mat";
    jointkin::test::writeTextFile(path, "this is not a MAT file\n1 2 3\n");
    expectError([&] { readMatTrial(path, {}); }, {path, "not a MAT file"});
}

// `first` with the variables of `second` appended after its own (matio
// refuses to write a name twice, so the file is put together by bytes).
void appendMatVariables(const std::string& first, const std::string& second) {
    const std::string extra = jointkin::test::readTextFile(second).substr(128);
    std::ofstream(first, std::ios::binary | std::ios::app) << extra;
}

TEST(MatReader, TwoVariablesOfOneNameAreAnErrorNamingIt) {
    // Found by fuzz_mat: a second `units` of 2 chars after one of 1 sized the
    // read of the first by the second (a heap over-read). MATLAB never writes
    // two variables of one name, so the file is refused, marker or not.
    const std::string dir = jointkin::test::makeTestDir();
    for (const MatFormat& format : {kV5, kV5Zlib}) {
        const std::string units = dir + "/units.mat", more = dir + "/more.mat";
        writeMatFile(units, format, makeDynamicVariables(), std::string("m"));
        writeMatFile(more, format, {}, std::string("mm"));
        appendMatVariables(units, more);
        expectError([&] { readMatTrial(units, {}); },
                    {units, "units", "two variables of this name"});
        const std::string markers = dir + "/markers.mat";
        writeMatFile(markers, format, makeDynamicVariables(), std::string("mm"));
        writeMatFile(more, format, {makeDynamicVariables()[2]});  // T1 again
        appendMatVariables(markers, more);
        expectError([&] { readMatTrial(markers, {}); },
                    {markers, "T1", "two variables of this name"});
    }
}

TEST(MatReader, MissingFileIsError) {
    const std::string path = jointkin::test::makeTestDir() + "/absent.mat";
    expectError([&] { readMatTrial(path, {}); }, {path});
}

TEST(MatReader, MatAndTrcOfTheSameDataReadIdentically) {
    const std::string dir = jointkin::test::makeTestDir();
    writeMatFile(dir + "/trial.MAT", kV5, makeDynamicVariables(), std::string("mm"));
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

// --- v7.3 files as Python and MATLAB write them -----------------------------
// tests/data/mat_v73/SOURCE.md: the same trial, MATLAB_class NULLPAD (h5py,
// hdf5storage) in one, NULLTERM (MATLAB) in the other.

TEST(MatReaderV73, PythonWrittenFileReadsLikeTheMatlabWrittenOne) {
    const std::string python = jointkin::test::dataPath("mat_v73/python_nullpad.mat");
    const MarkerTrial fromPython = readMatTrial(python, {});
    const MarkerTrial fromMatlab =
        readMatTrial(jointkin::test::dataPath("mat_v73/matlab_nullterm.mat"), {});
    expectSameTrial(fromPython, fromMatlab);
    // The values make_v73_files.py wrote.
    ASSERT_EQ(fromPython.labels, (std::vector<std::string>{"T1", "T2"}));
    EXPECT_EQ(fromPython.fileUnit, LengthUnit::Millimetre);
    EXPECT_EQ(fromPython.unitSource, "file");
    EXPECT_EQ(fromPython.time_s, (std::vector<double>{0.0, 0.01, 0.02, 0.03}));
    EXPECT_EQ(fromPython.findSampleRate(), 100.0);
    EXPECT_EQ(fromPython.rateSource, "rate variable");
    const double t1_mm[4][3] = {{263.5, 520.75, 708.125},
                                {264.5, 521.25, 707.125},
                                {265.0625, 522.0, 706.5},
                                {265.75, 522.875, 705.25}};
    for (int f = 0; f < 4; ++f)
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(fromPython.positions[0](c, f), t1_mm[f][c] * 1e-3) << f << "," << c;
    EXPECT_EQ(fromPython.positions[1](0, 1), 329.0 * 1e-3);
    EXPECT_TRUE(fromPython.positions[1].col(2).array().isNaN().all());
}

// Found by the fuzzer: HDF5 1.10 leaked 848 bytes opening this file (its root
// group's object header claims 808 MB). Now an Error before HDF5 opens it;
// the ctest mat_reader_v73_leak runs this test under valgrind when it can.
TEST(MatReaderV73, DamagedRootHeaderIsAnErrorWithoutALeak) {
    const std::string path = jointkin::test::dataPath("fuzz/mat_v73_hdf5_leak.mat");
    expectError([&] { readMatTrial(path, {}); },
                {path, "damaged v7.3 MAT file", "root group's object header", "past the end"});
}

// --- Hand-built v5 files --------------------------------------------------
// matio cannot write a malformed file, so the damage tests below build their
// bytes by hand after the MathWorks "MAT-File Format" (chapter 1): a 128-byte
// header, then data elements, each a tag (type, byte count) and its bytes;
// inside an array element (miMATRIX) every sub-element is padded to 8 bytes.
// Each test damages exactly one header and expects an Error naming it. The
// fuzz reproducers of /tmp/fuzz-crashes/mat are all of one of these kinds.
namespace v5 {

constexpr std::uint32_t miINT8 = 1, miINT16 = 3, miUINT16 = 4, miINT32 = 5, miUINT32 = 6,
                        miDOUBLE = 9, miMATRIX = 14, miCOMPRESSED = 15;
constexpr std::uint32_t mxCELL = 1, mxSTRUCT = 2, mxCHAR = 4, mxSPARSE = 5, mxDOUBLE = 6,
                        mxFUNCTION = 16, mxOPAQUE = 17;

// Byte order of the file being built (false: little-endian, as on x86).
struct Writer {
    bool bigEndian = false;

    std::string u32(std::uint32_t v) const {
        std::string b(4, '\0');
        for (int i = 0; i < 4; ++i)
            b[static_cast<std::size_t>(bigEndian ? 3 - i : i)] = static_cast<char>(v >> (8 * i));
        return b;
    }
    // A full tag and `data`, padded to 8 bytes.
    std::string element(std::uint32_t type, const std::string& data) const {
        return u32(type) + u32(static_cast<std::uint32_t>(data.size())) + data +
               std::string((8 - data.size() % 8) % 8, '\0');
    }
    // A tag whose byte count says `bytes` whatever follows (for damage).
    std::string tag(std::uint32_t type, std::uint32_t bytes) const {
        return u32(type) + u32(bytes);
    }
    // A small element: byte count in the upper 16 bits, data in the second word.
    std::string small(std::uint32_t type, const std::string& data, std::uint32_t bytes) const {
        return u32(bytes << 16 | type) + data + std::string(4 - data.size(), '\0');
    }
    std::string flags(std::uint32_t arrayClass, std::uint32_t extra = 0) const {
        return element(miUINT32, u32(arrayClass | extra) + u32(0));
    }
    std::string dims(const std::vector<std::int32_t>& d) const {
        std::string data;
        for (std::int32_t v : d) data += u32(static_cast<std::uint32_t>(v));
        return element(miINT32, data);
    }
    std::string name(const std::string& text) const {
        if (!text.empty() && text.size() <= 4)
            return small(miINT8, text, static_cast<std::uint32_t>(text.size()));
        return element(miINT8, text);
    }
    std::string doubles(const std::vector<double>& values) const {
        std::string data;
        for (double v : values) {
            std::uint64_t bits;
            std::memcpy(&bits, &v, 8);
            std::string b(8, '\0');
            for (int i = 0; i < 8; ++i)
                b[static_cast<std::size_t>(bigEndian ? 7 - i : i)] =
                    static_cast<char>(bits >> (8 * i));
            data += b;
        }
        return element(miDOUBLE, data);
    }
    std::string matrix(const std::string& contents) const { return element(miMATRIX, contents); }
    // A rows x cols double variable, column-major.
    std::string doubleVariable(const std::string& varName, std::int32_t rows, std::int32_t cols,
                               const std::vector<double>& values) const {
        return matrix(flags(mxDOUBLE) + dims({rows, cols}) + name(varName) + doubles(values));
    }
    // A 1 x N char variable stored as MATLAB does, UTF-16 code units.
    std::string charVariable(const std::string& varName, const std::string& text) const {
        std::string data;
        for (char c : text) data += bigEndian ? std::string{'\0', c} : std::string{c, '\0'};
        return matrix(flags(mxCHAR) + dims({1, static_cast<std::int32_t>(text.size())}) +
                      name(varName) + element(miUINT16, data));
    }
    std::string header() const {
        std::string h = "MATLAB 5.0 MAT-file, written by jointkin's mat_reader_test";
        h.resize(116, ' ');
        h += std::string(8, '\0');
        h += bigEndian ? std::string("\x01\x00MI", 4) : std::string("\x00\x01IM", 4);
        return h;
    }
};

// A zlib stream (RFC 1950) of stored deflate blocks (RFC 1951 3.2.4): valid
// input for inflate, made without a compressor.
std::string makeStoredZlib(const std::string& data) {
    std::string out = "\x78\x01";
    std::size_t pos = 0;
    do {
        const std::size_t n = std::min<std::size_t>(65535, data.size() - pos);
        out += static_cast<char>(pos + n == data.size() ? 1 : 0);
        out += static_cast<char>(n & 0xff);
        out += static_cast<char>(n >> 8);
        out += static_cast<char>(~n & 0xff);
        out += static_cast<char>((~n >> 8) & 0xff);
        out += data.substr(pos, n);
        pos += n;
    } while (pos < data.size());
    std::uint32_t a = 1, b = 0;
    for (unsigned char c : data) {
        a = (a + c) % 65521;
        b = (b + a) % 65521;
    }
    for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((b << 16 | a) >> shift);
    return out;
}

// A miCOMPRESSED element around `element`; top-level elements are not padded.
std::string compress(const Writer& w, const std::string& element) {
    const std::string z = makeStoredZlib(element);
    return w.tag(miCOMPRESSED, static_cast<std::uint32_t>(z.size())) + z;
}

// One frame of marker T1 in mm, time and units: the valid part of every file.
std::vector<std::string> makeTrialVariables(const Writer& w) {
    return {w.doubleVariable("T1", 1, 3, {263.9885, 520.7175, 708.1314}),
            w.doubleVariable("time", 1, 1, {0.0}), w.charVariable("units", "mm")};
}
std::string makeTrialElements(const Writer& w) {
    std::string bytes;
    for (const std::string& variable : makeTrialVariables(w)) bytes += variable;
    return bytes;
}

std::string writeFile(const std::string& name, const std::string& bytes) {
    const std::string path = jointkin::test::makeTestDir() + "/" + name;
    jointkin::test::writeTextFile(path, bytes);
    return path;
}

}  // namespace v5

void expectLayoutError(const std::string& bytes, std::vector<std::string> parts) {
    const std::string path = v5::writeFile("damaged.mat", bytes);
    parts.insert(parts.begin(), path);
    expectError([&] { readMatTrial(path, {}); }, parts);
}

// The builder itself: a well-formed hand-built file, plain, compressed and
// big-endian, reads like matio's own files, so the damage below is the only
// thing wrong with the damaged ones.
TEST(MatReaderLayout, HandBuiltFilesReadInEveryByteOrderAndCompression) {
    for (bool bigEndian : {false, true}) {
        const v5::Writer w{bigEndian};
        for (bool compressed : {false, true}) {
            std::string body;
            for (const std::string& variable : makeTrialVariables(w))
                body += compressed ? v5::compress(w, variable) : variable;
            const std::string path = v5::writeFile("trial.mat", w.header() + body);
            const MarkerTrial trial = readMatTrial(path, {});
            ASSERT_EQ(trial.labels, std::vector<std::string>{"T1"})
                << "big-endian " << bigEndian << " compressed " << compressed;
            EXPECT_EQ(trial.fileUnit, LengthUnit::Millimetre);
            EXPECT_EQ(trial.positions[0](1, 0), 520.7175 * 1e-3);
        }
    }
}

// MATLAB may store a double array's values in a smaller integer type. Such a
// file is not read from memory but by matio, which converts them.
TEST(MatReaderLayout, DoublesStoredAsIntegersReadAsTheirValues) {
    const v5::Writer w;
    std::string stored;
    for (std::uint32_t v : {264u, 521u, 708u}) stored += w.u32(v).substr(0, 2);
    const std::string path = v5::writeFile(
        "int16.mat", w.header() +
                         w.matrix(w.flags(v5::mxDOUBLE) + w.dims({1, 3}) + w.name("T1") +
                                  w.element(v5::miINT16, stored)) +
                         w.doubleVariable("time", 1, 1, {0.0}) + w.charVariable("units", "mm"));
    const MarkerTrial trial = readMatTrial(path, {});
    ASSERT_EQ(trial.labels, std::vector<std::string>{"T1"});
    EXPECT_EQ(trial.positions[0](0, 0), 264 * 0.001);
    EXPECT_EQ(trial.positions[0](1, 0), 521 * 0.001);
    EXPECT_EQ(trial.positions[0](2, 0), 708 * 0.001);
}

// matio stops listing variables at the first element that is neither an
// array nor compressed; so does the check, and the trial before it loads.
TEST(MatReaderLayout, TrailingNonArrayElementEndsTheFile) {
    const v5::Writer w;
    const std::string path = v5::writeFile(
        "trailing.mat", w.header() + makeTrialElements(w) + w.element(v5::miINT32, w.u32(7)));
    EXPECT_EQ(readMatTrial(path, {}).labels, std::vector<std::string>{"T1"});
}

// Reproducer class 1 (63 of 101 fuzz findings): a dimensions sub-element
// claiming far more bytes than its 72-byte variable; matio allocated 8 bytes
// per claimed dimension (3.7 GB).
TEST(MatReaderLayout, DimensionsLargerThanTheirArrayAreAnError) {
    const v5::Writer w;
    const std::string bad = w.matrix(w.flags(v5::mxDOUBLE) + w.tag(v5::miINT32, 0x6d6d0008) +
                                     w.u32(1) + w.u32(3) + w.name("PSIS") + w.doubles({1, 2, 3}));
    expectLayoutError(w.header() + makeTrialElements(w) + bad,
                      {"data element at byte", "dimensions element claims 1835859976 bytes",
                       "only 48 left", "corrupt"});
}

// Reproducer class 2: a name claiming more bytes than its array holds.
TEST(MatReaderLayout, NameLargerThanItsArrayIsAnError) {
    const v5::Writer w;
    const std::string bad = w.matrix(w.flags(v5::mxDOUBLE) + w.dims({1, 3}) +
                                     w.tag(v5::miINT8, 0xe4000000) + "PSIS" + w.doubles({1, 2, 3}));
    expectLayoutError(w.header() + bad + makeTrialElements(w),
                      {"data element at byte 128", "name element claims 3825205248 bytes"});
}

// Reproducer class 3: a small (packed) element claiming more than 4 bytes,
// in the array flags, the dimensions or the name.
TEST(MatReaderLayout, SmallElementOfMoreThanFourBytesIsAnError) {
    const v5::Writer w;
    const std::string dims = w.dims({1, 3}), name = w.name("T2"), data = w.doubles({1, 2, 3});
    const std::string flags = w.flags(v5::mxDOUBLE);
    expectLayoutError(w.header() + w.matrix(w.small(v5::miUINT32, "\x06", 6) + w.u32(0) + w.u32(0) +
                                            dims + name + data),
                      {"array flags element is a small data element claiming 6 bytes"});
    expectLayoutError(w.header() + w.matrix(flags + w.small(v5::miINT32, "", 200) + name + data),
                      {"dimensions element is a small data element claiming 200 bytes"});
    expectLayoutError(w.header() + w.matrix(flags + dims + w.small(v5::miINT8, "T2", 9) + data),
                      {"name element is a small data element claiming 9 bytes"});
}

// Reproducer class 4: sub-elements of the wrong type, which matio reads as
// something else (here: flags of type 0, dimensions as miDOUBLE, a miDOUBLE
// name), also inside a compressed variable.
TEST(MatReaderLayout, SubElementsOfTheWrongTypeAreAnError) {
    const v5::Writer w;
    const std::string dims = w.dims({1, 3}), name = w.name("T2"), data = w.doubles({1, 2, 3});
    const std::string flags = w.flags(v5::mxDOUBLE);
    const std::string badFlags = w.matrix(w.element(0, w.u32(6) + w.u32(0)) + dims + name + data);
    expectLayoutError(w.header() + badFlags,
                      {"array flags element must be miUINT32 with 8 bytes, got type 0"});
    expectLayoutError(w.header() + v5::compress(w, badFlags),
                      {"compressed data element at byte 128", "must be miUINT32"});
    expectLayoutError(w.header() + w.matrix(flags + w.doubles({1, 3}) + name + data),
                      {"dimensions element must be miINT32", "got miDOUBLE of 16 bytes"});
    expectLayoutError(w.header() + w.matrix(flags + dims + w.doubles({2}) + data),
                      {"name element must be miINT8, got miDOUBLE"});
}

// Reproducer class 5: dimensions that disagree with the data's byte count
// (matio allocates for the dimensions and reads past the data).
TEST(MatReaderLayout, DimensionsInconsistentWithTheDataAreAnError) {
    const v5::Writer w;
    expectLayoutError(w.header() + w.doubleVariable("T1", 4, 3, {1, 2, 3}),
                      {"variable 'T1' (data element at byte 128)",
                       "dimensions 4x3 need 12 values of miDOUBLE (8 bytes each)",
                       "the real part holds 24 bytes", "corrupt"});
    expectLayoutError(w.header() + w.doubleVariable("T1", -1, 3, {}),
                      {"variable 'T1'", "negative dimension in -1x3"});
    // A real part claiming more bytes than its array has left.
    expectLayoutError(w.header() + w.matrix(w.flags(v5::mxDOUBLE) + w.dims({1, 3}) + w.name("T1") +
                                            w.tag(v5::miDOUBLE, 4096) + std::string(24, '\0')),
                      {"variable 'T1'", "real part claims 4096 bytes", "only 24 left"});
    // A complex array needs its imaginary part.
    expectLayoutError(w.header() + w.matrix(w.flags(v5::mxDOUBLE, 0x0800) + w.dims({1, 3}) +
                                            w.name("T1") + w.doubles({1, 2, 3})),
                      {"variable 'T1'", "expected the imaginary part", "ends there"});
}

// A cell element claiming more bytes than its cell has left.
TEST(MatReaderLayout, NestedElementLargerThanItsParentIsAnError) {
    const v5::Writer w;
    const std::string inner = w.flags(v5::mxDOUBLE) + w.dims({1, 1}) + w.name("") + w.doubles({5});
    const std::string cell = w.matrix(w.flags(v5::mxCELL) + w.dims({1, 1}) + w.name("__c") +
                                      w.tag(v5::miMATRIX, 4000) + inner);
    expectLayoutError(
        w.header() + makeTrialElements(w) + cell,
        {"variable '__c{1}'", "array element claims 4000 bytes", "its parent has only 56 left"});
    // ... and the same cell, well-formed, is skipped by name.
    const std::string good =
        w.matrix(w.flags(v5::mxCELL) + w.dims({1, 1}) + w.name("__c") + w.matrix(inner));
    const std::string path = v5::writeFile("good.mat", w.header() + makeTrialElements(w) + good);
    EXPECT_EQ(readMatTrial(path, {}).labels, std::vector<std::string>{"T1"});
}

// Cells and structs must hold as many elements as their dimensions say:
// matio allocates a pointer per element before reading any.
TEST(MatReaderLayout, CellOrStructWithFewerElementsThanItsDimensionsIsAnError) {
    const v5::Writer w;
    const std::string empty = w.tag(v5::miMATRIX, 0);
    expectLayoutError(
        w.header() + w.matrix(w.flags(v5::mxCELL) + w.dims({3, 1}) + w.name("__c") + empty + empty),
        {"variable '__c'", "a 3x1 cell array needs 3 elements", "ends after 2"});
    const std::string fieldNames =
        w.small(v5::miINT32, w.u32(8), 4) +
        w.element(v5::miINT8, std::string("a\0\0\0\0\0\0\0b\0\0\0\0\0\0\0", 16));
    expectLayoutError(w.header() + w.matrix(w.flags(v5::mxSTRUCT) + w.dims({1, 1}) + w.name("__s") +
                                            fieldNames + empty),
                      {"variable '__s'", "needs 2 field arrays", "ends after 1"});
    // A field's array carrying a long name, which matio would read as its data.
    expectLayoutError(
        w.header() + w.matrix(w.flags(v5::mxSTRUCT) + w.dims({1, 1}) + w.name("__s") +
                              w.small(v5::miINT32, w.u32(8), 4) +
                              w.element(v5::miINT8, std::string("a\0\0\0\0\0\0\0", 8)) +
                              w.matrix(w.flags(v5::mxDOUBLE) + w.dims({1, 1}) + w.name("longname") +
                                       w.doubles({1}))),
        {"variable '__s.a'", "carries a name of 8 bytes"});
    // A sparse array's column starts must number columns + 1.
    expectLayoutError(
        w.header() + w.matrix(w.flags(v5::mxSPARSE) + w.dims({3, 3}) + w.name("__sp") +
                              w.element(v5::miINT32, w.u32(0)) +
                              w.element(v5::miINT32, w.u32(0) + w.u32(1)) + w.doubles({7})),
        {"variable '__sp'", "3 columns needs 4 column starts (jc), got 2"});
}

// A compressed cell of a million by a million elements with nothing in it:
// matio would calloc 8 TB of pointers.
TEST(MatReaderLayout, HugeDimensionsInACompressedVariableAreAnError) {
    const v5::Writer w;
    expectLayoutError(w.header() + makeTrialElements(w) +
                          v5::compress(w, w.matrix(w.flags(v5::mxCELL) +
                                                   w.dims({1000000, 1000000}) + w.name("__c"))),
                      {"variable '__c' (compressed data element at byte",
                       "1000000x1000000 cell array needs "
                       "1000000000000 elements",
                       "ends after 0"});
    expectLayoutError(w.header() + v5::compress(w, w.doubleVariable("T1", 100000, 100000, {1})),
                      {"variable 'T1' (compressed data element at byte 128)",
                       "need 10000000000 values of miDOUBLE"});
    // A compressed variable claiming more than zlib could expand its bytes to.
    const std::string z = v5::makeStoredZlib(w.tag(v5::miMATRIX, 0xfffffff0));
    expectLayoutError(
        w.header() + w.tag(v5::miCOMPRESSED, static_cast<std::uint32_t>(z.size())) + z,
        {"compressed data element at byte 128", "claims 4294967280 bytes uncompressed"});
}

TEST(MatReaderLayout, TruncatedOrCorruptCompressedStreamIsAnError) {
    const v5::Writer w;
    const std::string variable = w.doubleVariable("T1", 1, 3, {1, 2, 3});
    // The stream is cut short: the element's byte count matches what is left.
    const std::string z = v5::makeStoredZlib(variable);
    const std::string cut = z.substr(0, z.size() - 20);
    expectLayoutError(
        w.header() + w.tag(v5::miCOMPRESSED, static_cast<std::uint32_t>(cut.size())) + cut,
        {"variable 'T1' (compressed data element at byte 128)", "the compressed data are cut off",
         "truncated or corrupt"});
    // The stream is complete but holds less than its array element declares.
    std::string claimsMore = variable;
    claimsMore.replace(4, 4, w.u32(static_cast<std::uint32_t>(variable.size() - 8 + 64)));
    expectLayoutError(w.header() + v5::compress(w, claimsMore),
                      {"variable 'T1' (compressed data element at byte 128)",
                       "the compressed stream ends after " + std::to_string(variable.size()) +
                           " decompressed bytes"});
    // A damaged stored-block length (LEN and NLEN must be complements).
    std::string damaged = z;
    damaged[5] = static_cast<char>(damaged[5] ^ 0x01);
    expectLayoutError(
        w.header() + w.tag(v5::miCOMPRESSED, static_cast<std::uint32_t>(damaged.size())) + damaged,
        {"compressed data element at byte 128", "the compressed data are corrupt (zlib: "});
    // Not a zlib stream at all (the header's check bits are wrong).
    std::string notZlib = z;
    notZlib[1] = static_cast<char>(notZlib[1] ^ 0x01);
    expectLayoutError(
        w.header() + w.tag(v5::miCOMPRESSED, static_cast<std::uint32_t>(notZlib.size())) + notZlib,
        {"compressed data element at byte 128", "do not start with a zlib header"});
}

// Deeper than 32 levels, or more than 10000 nested arrays, is refused.
TEST(MatReaderLayout, DeepOrHugeNestingIsAnError) {
    const v5::Writer w;
    std::string nested =
        w.matrix(w.flags(v5::mxDOUBLE) + w.dims({0, 0}) + w.name("") + w.element(v5::miDOUBLE, ""));
    for (int level = 0; level < 40; ++level)
        nested = w.matrix(w.flags(v5::mxCELL) + w.dims({1, 1}) + w.name(level == 39 ? "__d" : "") +
                          nested);
    expectLayoutError(w.header() + nested, {"variable '__d{1}{1}", "nested more than 32 levels"});

    std::string cells;
    for (int i = 0; i < 10001; ++i) cells += w.tag(v5::miMATRIX, 0);
    expectLayoutError(
        w.header() + w.matrix(w.flags(v5::mxCELL) + w.dims({1, 10001}) + w.name("__c") + cells),
        {"variable '__c{10001}'", "more than 10000 cell elements and struct fields"});
}

// Classes jointkin does not read, whose layout matio would misparse.
TEST(MatReaderLayout, OpaqueAndFunctionHandleVariablesAreRefused) {
    const v5::Writer w;
    expectLayoutError(w.header() + w.matrix(w.flags(v5::mxOPAQUE) + w.name("obj") +
                                            w.element(v5::miINT8, "MCOS")),
                      {"data element at byte 128", "class opaque", "not supported"});
    expectLayoutError(w.header() + w.matrix(w.flags(v5::mxFUNCTION) + w.dims({1, 1}) + w.name("f") +
                                            w.tag(v5::miMATRIX, 0)),
                      {"variable 'f'", "class function handle is not supported"});
}

// Well-formed nested variables of every kind matio writes (struct, cell,
// char, logical, sparse, complex, empty) are parsed and skipped by name: the
// markers read exactly as without them.
TEST_P(MatReaderVersion, WellFormedNestedVariablesAreSkipped) {
    const std::string dir = jointkin::test::makeTestDir();
    writeMatFile(dir + "/plain.mat", GetParam(), makeDynamicVariables(), std::string("mm"));
    writeMatFile(dir + "/nested.mat", GetParam(), makeDynamicVariables(), std::string("mm"));
    mat_t* mat = Mat_Open((dir + "/nested.mat").c_str(), MAT_ACC_RDWR);
    ASSERT_NE(mat, nullptr);
    std::size_t d1x1[2] = {1, 1}, d1x2[2] = {1, 2}, d1x3[2] = {1, 3}, d0x0[2] = {0, 0},
                d3x3[2] = {3, 3};
    char text[3] = {'a', 'b', 'c'};
    double re[2] = {1, -1}, im[2] = {0.5, 2}, values[2] = {7, 9};
    mat_uint8_t mask[3] = {1, 0, 1};
    mat_complex_split_t complexParts = {re, im};
    mat_uint32_t ir[2] = {0, 2}, jc[4] = {0, 1, 1, 2};
    mat_sparse_t sparse = {2, ir, 2, jc, 4, 2, values};
    matvar_t* cell = Mat_VarCreate("c", MAT_C_CELL, MAT_T_CELL, 2, d1x2, nullptr, 0);
    Mat_VarSetCell(cell, 0, Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, d1x3, text, 0));
    Mat_VarSetCell(cell, 1,
                   Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, d0x0, nullptr, 0));
    const char* fields[4] = {"cell", "mask", "sparse", "complex"};
    matvar_t* meta = Mat_VarCreateStruct("__meta", 2, d1x1, fields, 4);
    Mat_VarSetStructFieldByName(meta, "cell", 0, cell);
    Mat_VarSetStructFieldByName(
        meta, "mask", 0,
        Mat_VarCreate(nullptr, MAT_C_UINT8, MAT_T_UINT8, 2, d1x3, mask, MAT_F_LOGICAL));
    Mat_VarSetStructFieldByName(
        meta, "sparse", 0, Mat_VarCreate(nullptr, MAT_C_SPARSE, MAT_T_DOUBLE, 2, d3x3, &sparse, 0));
    Mat_VarSetStructFieldByName(
        meta, "complex", 0,
        Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, d1x2, &complexParts, MAT_F_COMPLEX));
    EXPECT_EQ(Mat_VarWrite(mat, meta, GetParam().compression), 0);
    Mat_VarFree(meta);
    Mat_Close(mat);
    expectSameTrial(readMatTrial(dir + "/plain.mat", {}), readMatTrial(dir + "/nested.mat", {}));
}

}  // namespace
