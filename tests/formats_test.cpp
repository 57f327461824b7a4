// One synthetic trial stored as C3D, TRC, CSV and MAT must read back as the
// same markers, give the same joint angles, and be reported alike by
// `jointkin inspect`.
//
// The common data are the jump of examples/jump_dynamic.mat, with every
// coordinate rounded to a float in mm (C3D stores 32-bit floats, so only
// float-representable values survive every format exactly) and a few samples
// made missing. Each file is written independently of the library's readers:
// C3D by writeC3dFile, TRC by hand here (%.17g), CSV by writeTrialCsv, MAT by
// scipy.io.savemat.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "jointkin/c3d_reader.h"
#include "jointkin/c3d_writer.h"
#include "jointkin/kinematics.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace {

using jointkin::LengthUnit;
using jointkin::MarkerTrial;
using jointkin::TrialReadOptions;
namespace test = jointkin::test;

using jointkin::test::kNaN;
constexpr double kRate_hz = 100;

// The common data: mm values (floats, as doubles) and the trial every reader
// must produce from them (value_mm * metresPer(mm), as the readers convert).
struct CommonTrial {
    std::vector<std::string> labels;
    std::vector<Eigen::Matrix3Xd> points_mm;  // NaN where missing
    std::vector<double> time_s;
    MarkerTrial expected;
};

CommonTrial makeCommonTrial() {
    const MarkerTrial source =
        jointkin::readTrial(test::sourcePath("examples/jump_dynamic.mat"), TrialReadOptions{});
    CommonTrial common;
    common.labels = source.labels;
    const long n = source.frameCount();
    for (long f = 0; f < n; ++f) common.time_s.push_back(static_cast<double>(f) / kRate_hz);
    for (const Eigen::Matrix3Xd& p_m : source.positions) {
        Eigen::Matrix3Xd p_mm(3, n);
        for (Eigen::Index k = 0; k < p_mm.size(); ++k)
            p_mm(k) = static_cast<double>(static_cast<float>(p_m(k) * 1000));
        common.points_mm.push_back(p_mm);
    }
    // Missing samples: one frame of the first marker, a gap in the last.
    common.points_mm.front().col(7).setConstant(kNaN);
    common.points_mm.back().middleCols(120, 5).setConstant(kNaN);

    common.expected.sourceFile = "common";
    common.expected.fileUnit = LengthUnit::Millimetre;
    common.expected.time_s = common.time_s;
    for (size_t m = 0; m < common.labels.size(); ++m)
        common.expected.addMarker(
            common.labels[m], common.points_mm[m] * jointkin::metresPer(LengthUnit::Millimetre));
    return common;
}

std::string writeC3d(const CommonTrial& common, const std::string& dir) {
    jointkin::C3dFile file;
    file.scale = -1;
    file.rate_hz = kRate_hz;
    file.firstFrame = 1;
    file.lastFrame = static_cast<int>(common.time_s.size());
    file.units = "mm";
    file.labels = common.labels;
    file.labelSubjects.assign(common.labels.size(), "");
    file.descriptions.assign(common.labels.size(), "");
    for (const Eigen::Matrix3Xd& p : common.points_mm) {
        file.points.push_back(p);
        Eigen::RowVectorXd residual(p.cols());
        for (Eigen::Index f = 0; f < p.cols(); ++f) residual(f) = p.col(f).hasNaN() ? -1 : 0;
        file.residuals.push_back(residual);
    }
    const std::string path = dir + "/jump.c3d";
    jointkin::writeC3dFile(path, file);
    return path;
}

std::string formatNumber(double value) {
    if (std::isnan(value)) return "";
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", value);
    return text;
}

std::string writeTrc(const CommonTrial& common, const std::string& dir) {
    const size_t n = common.time_s.size(), markers = common.labels.size();
    std::ostringstream out;
    out << "PathFileType\t4\t(X/Y/Z)\tjump.trc\n"
        << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
           "OrigDataStartFrame\tOrigNumFrames\n"
        << kRate_hz << "\t" << kRate_hz << "\t" << n << "\t" << markers << "\tmm\t" << kRate_hz
        << "\t1\t" << n << "\n"
        << "Frame#\tTime";
    for (const std::string& label : common.labels) out << "\t" << label << "\t\t";
    out << "\n\t";
    for (size_t m = 1; m <= markers; ++m) out << "\tX" << m << "\tY" << m << "\tZ" << m;
    out << "\n\n";
    for (size_t f = 0; f < n; ++f) {
        out << f + 1 << "\t" << formatNumber(common.time_s[f]);
        for (const Eigen::Matrix3Xd& p : common.points_mm)
            for (Eigen::Index c = 0; c < 3; ++c)
                out << "\t" << formatNumber(p(c, static_cast<Eigen::Index>(f)));
        out << "\n";
    }
    const std::string path = dir + "/jump.trc";
    test::writeTextFile(path, out.str());
    return path;
}

std::string writeCsv(const CommonTrial& common, const std::string& dir) {
    const std::string path = dir + "/jump.csv";
    jointkin::writeTrialCsv(common.expected, path);
    return path;
}

// The .mat through Debian's python3 + scipy (an independent writer): the
// numbers go over as raw little-endian doubles, so nothing is rounded.
std::string writeMat(const CommonTrial& common, const std::string& dir) {
    const long n = static_cast<long>(common.time_s.size());
    {
        std::ofstream data(dir + "/mat_data.bin", std::ios::binary);
        data.write(reinterpret_cast<const char*>(common.time_s.data()),
                   static_cast<std::streamsize>(n * sizeof(double)));
        for (const Eigen::Matrix3Xd& p : common.points_mm)  // frame after frame: x, y, z
            data.write(reinterpret_cast<const char*>(p.data()),
                       static_cast<std::streamsize>(3 * n * sizeof(double)));
    }
    std::string names;
    for (const std::string& label : common.labels) names += label + "\n";
    test::writeTextFile(dir + "/mat_names.txt", names);
    test::writeTextFile(dir + "/write_mat.py",
                        "import sys\n"
                        "import numpy as np\n"
                        "import scipy.io\n"
                        "folder, n = sys.argv[1], int(sys.argv[2])\n"
                        "names = open(folder + '/mat_names.txt').read().split()\n"
                        "raw = np.fromfile(folder + '/mat_data.bin', dtype='<f8')\n"
                        "out = {'time': raw[:n].reshape(n, 1), 'units': 'mm'}\n"
                        "for k, name in enumerate(names):\n"
                        "    out[name] = raw[n + 3 * n * k : n + 3 * n * (k + 1)].reshape(n, 3)\n"
                        "scipy.io.savemat(folder + '/jump.mat', out)\n");
    const std::string command =
        "/usr/bin/python3 '" + dir + "/write_mat.py' '" + dir + "' " + std::to_string(n);
    EXPECT_EQ(std::system(command.c_str()), 0) << command << " (needs python3-scipy)";
    return dir + "/jump.mat";
}

// Format name -> file, each holding the common trial.
std::map<std::string, std::string> writeAllFormats(const CommonTrial& common) {
    const std::string dir = test::makeTestDir("files");
    return {{"c3d", writeC3d(common, dir)},
            {"trc", writeTrc(common, dir)},
            {"csv", writeCsv(common, dir)},
            {"mat", writeMat(common, dir)}};
}

// The unit every file stores; CSV cannot say so, the option gives it.
TrialReadOptions makeReadOptions(const std::string& format) {
    TrialReadOptions options;
    if (format == "csv") options.unit = LengthUnit::Millimetre;
    return options;
}

std::vector<std::string> sorted(std::vector<std::string> labels) {
    std::sort(labels.begin(), labels.end());
    return labels;
}

// Bitwise equality, NaN equal to NaN.
bool isSame(double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || a == b;
}

TEST(Formats, EveryFormatReadsTheSameMarkers) {
    const CommonTrial common = makeCommonTrial();
    for (const auto& [format, path] : writeAllFormats(common)) {
        SCOPED_TRACE(format);
        const MarkerTrial trial = jointkin::readTrial(path, makeReadOptions(format));
        EXPECT_EQ(trial.fileUnit, LengthUnit::Millimetre);
        ASSERT_EQ(sorted(trial.labels), sorted(common.labels));
        ASSERT_EQ(trial.frameCount(), 247);
        EXPECT_EQ(trial.time_s, common.time_s);
        long differences = 0, missing = 0;
        for (int m = 0; m < trial.markerCount(); ++m) {
            const Eigen::Matrix3Xd& want =
                common.expected.positions[common.expected.findMarker(trial.labels[m])];
            const Eigen::Matrix3Xd& got = trial.positions[m];
            for (Eigen::Index k = 0; k < want.size(); ++k) {
                differences += isSame(got(k), want(k)) ? 0 : 1;
                missing += std::isnan(got(k)) ? 1 : 0;
            }
        }
        EXPECT_EQ(differences, 0);
        EXPECT_EQ(missing, 3 * (1 + 5));
    }
}

TEST(Formats, EveryFormatGivesTheSameAngles) {
    const CommonTrial common = makeCommonTrial();
    const jointkin::Model model =
        jointkin::readModelFile(test::sourcePath("models/knee_right.xml"));
    const jointkin::Calibration calibration = jointkin::calcCalibration(
        model,
        jointkin::readTrial(test::sourcePath("examples/static_trial.mat"), TrialReadOptions{}));
    const jointkin::TrialKinematics reference =
        jointkin::calcTrialKinematics(model, calibration, common.expected);
    // The missing samples (frame 7 of the first marker, frames 120-124 of the
    // last) invalidate exactly their frames.
    long valid = 0;
    for (long f = 0; f < 247; ++f) valid += reference.joints[0].isValid(f) ? 1 : 0;
    EXPECT_EQ(valid, 247 - 6);

    for (const auto& [format, path] : writeAllFormats(common)) {
        SCOPED_TRACE(format);
        const jointkin::TrialKinematics got = jointkin::calcTrialKinematics(
            model, calibration, jointkin::readTrial(path, makeReadOptions(format)));
        ASSERT_EQ(got.joints.size(), reference.joints.size());
        for (size_t j = 0; j < got.joints.size(); ++j) {
            EXPECT_EQ(got.joints[j].flags, reference.joints[j].flags);
            ASSERT_EQ(got.joints[j].sets.size(), reference.joints[j].sets.size());
            for (size_t s = 0; s < got.joints[j].sets.size(); ++s) {
                const auto& a = got.joints[j].sets[s];
                const auto& b = reference.joints[j].sets[s];
                ASSERT_EQ(a.rows(), b.rows());
                long differences = 0;
                for (Eigen::Index k = 0; k < a.size(); ++k)
                    differences += isSame(a(k), b(k)) ? 0 : 1;
                EXPECT_EQ(differences, 0) << "joint " << j << " angle set " << s;
            }
        }
    }
}

using jointkin::test::parseMarkerTable;

TEST(Formats, InspectReportsTheSameLabelsAndFrames) {
    const CommonTrial common = makeCommonTrial();
    std::map<std::string, long> expected;
    for (size_t m = 0; m < common.labels.size(); ++m)
        expected[common.labels[m]] = m == 0 ? 1 : m + 1 == common.labels.size() ? 5 : 0;
    for (const auto& [format, path] : writeAllFormats(common)) {
        SCOPED_TRACE(format);
        const test::CliResult r = test::runCli({"inspect", path});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_NE(r.out.find("frames:   247\n"), std::string::npos) << r.out;
        // The rate's source: the header where the format has one, else the time steps.
        const std::map<std::string, std::string> sources = {{"c3d", "POINT:RATE"},
                                                            {"trc", "DataRate"},
                                                            {"csv", "time column"},
                                                            {"mat", "time column"}};
        EXPECT_NE(r.out.find("rate:     100 Hz (from " + sources.at(format) + ")\n"),
                  std::string::npos)
            << r.out;
        EXPECT_NE(r.out.find("markers:  6\n"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("unit:     mm ("), std::string::npos) << r.out;
        EXPECT_EQ(parseMarkerTable(r.out), expected) << r.out;
    }
}

// ---- the format table ---------------------------------------------------------

TEST(TrialFormat, ByExtensionInAnyCase) {
    const auto nameOf = [](const std::string& path) {
        const jointkin::TrialFormatInfo* format = jointkin::findTrialFormat(path);
        return format ? format->name : std::string("unknown");
    };
    EXPECT_EQ(nameOf("a/b.C3D"), "C3D");
    EXPECT_EQ(nameOf("b.csv"), "CSV (wide)");
    EXPECT_EQ(nameOf("b.Mat"), "MATLAB .mat");
    EXPECT_EQ(nameOf("b.txt"), "unknown");
    EXPECT_FALSE(jointkin::findTrialFormat("b.csv")->canDeclareUnit);
    EXPECT_TRUE(jointkin::findTrialFormat("b.c3d")->canDeclareUnit);
}

TEST(TrialFormat, TheTableListsEveryFormatOnce) {
    std::vector<std::string> extensions;
    for (const jointkin::TrialFormatInfo& format : jointkin::trialFormats()) {
        ASSERT_NE(format.read, nullptr) << format.name;
        EXPECT_FALSE(format.rateSource.empty()) << format.name;
        for (const std::string& e : format.extensions) {
            EXPECT_EQ(jointkin::findTrialFormat("x" + e), &format) << e;
            extensions.push_back(e);
        }
    }
    EXPECT_EQ(extensions, (std::vector<std::string>{".c3d", ".csv", ".mat", ".trc"}));
    EXPECT_EQ(jointkin::describeTrialFormats(),
              "C3D (.c3d), CSV (wide) (.csv), MATLAB .mat (.mat), OpenSim TRC (.trc)");
    test::expectError([] { jointkin::readTrial("walk.txt", {}); },
                      {"walk.txt", "unsupported trial file type ('.txt')",
                       "supported extensions are .c3d, .csv, .mat and .trc (any case)"});
}

// A FIFO would block the read forever: every reader refuses it by its type
// (docs/inputs.md), and a file over the trial limit by its size.
TEST(TrialFormat, EveryReaderRefusesAFifoAtOnceAndAFileOverTheLimit) {
    const std::string dir = test::makeTestDir();
    for (const jointkin::TrialFormatInfo& format : jointkin::trialFormats()) {
        const std::string fifo = dir + "/pipe" + format.extensions[0];
        test::expectErrorWithoutBlocking(
            fifo, [&] { format.read(fifo, {}); },
            {fifo, "a FIFO (named pipe); only regular files are read as a trial"});
    }
    const std::string big = dir + "/big.trc";
    test::writeTextFile(big, std::string((1 << 20) + 1, '\n'));
    ::setenv("JOINTKIN_MAX_TRIAL_MB", "1", 1);
    test::expectError([&] { jointkin::readTrial(big, {}); },
                      {big, "2 MiB, more than the 1 MiB a trial may have",
                       "set JOINTKIN_MAX_TRIAL_MB to a larger number"});
    ::unsetenv("JOINTKIN_MAX_TRIAL_MB");
}

TEST(TrialFormat, AWriterReadsBackThroughItsRow) {
    const MarkerTrial trial = test::readExampleTrial("examples/jump_dynamic.mat");
    for (const jointkin::TrialFormatInfo& format : jointkin::trialFormats()) {
        if (!format.write) continue;
        const std::string path = test::makeTestDir(format.name) + "/jump" + format.extensions[0];
        format.write(trial, path);
        TrialReadOptions mm;
        mm.unit = LengthUnit::Millimetre;
        test::expectSameTrial(trial, jointkin::readTrial(path, mm));
    }
}

}  // namespace
