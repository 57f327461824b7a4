// C3D reader: the public C3D.org sample files (the same recording stored by
// Intel, SGI/MIPS and DEC processors, as scaled integers and as floats),
// round trips through writeC3dFile, and damaged files.
#include "jointkin/c3d_reader.h"
#include "jointkin/c3d_writer.h"
#include "jointkin/marker_trial.h"
#include "jointkin/trial_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using test::dataPath;
using test::makeTestDir;

std::vector<std::uint8_t> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) ADD_FAILURE() << "cannot read " << path;
    return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
}

void putFloatLe(std::vector<std::uint8_t>& bytes, std::size_t pos, float value) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    for (std::size_t k = 0; k < 4; ++k)
        bytes.at(pos + k) = static_cast<std::uint8_t>((bits >> (8 * k)) & 0xffu);
}

void putI16Le(std::vector<std::uint8_t>& bytes, std::size_t pos, int value) {
    bytes.at(pos) = static_cast<std::uint8_t>(value & 0xff);
    bytes.at(pos + 1) = static_cast<std::uint8_t>((value >> 8) & 0xff);
}

/// Reads `path` both ways; a jointkin::Error is fine, anything else fails.
/// Returns true when the file was read.
bool readOrReject(const std::string& path) {
    try {
        readC3dFile(path);
        TrialReadOptions options;
        options.unit = LengthUnit::Millimetre;
        readC3dTrial(path, options);
        return true;
    } catch (const Error&) {
        return false;
    }
}

/// Expects `fn` to throw jointkin::Error whose message holds every `parts`.
template <class Fn>
void expectError(Fn fn, const std::vector<std::string>& parts) {
    try {
        fn();
        ADD_FAILURE() << "expected jointkin::Error";
    } catch (const Error& e) {
        const std::string message = e.what();
        for (const std::string& part : parts)
            EXPECT_NE(message.find(part), std::string::npos)
                << "'" << part << "' not in: " << message;
    }
}

// ---- sample files ---------------------------------------------------------

struct SampleFile {
    std::string name;
    C3dProcessor processor;
    bool isFloat;
    std::size_t eventCount;  ///< header events stored in this file
    int identicalTo;         ///< index of a file with bit-identical points, or -1
    /// Largest distance of an integer file from the float files, in units of
    /// |POINT:SCALE|: 0.5 when the writer rounded, 1 when it truncated.
    double stepsFromFloat;
};

/// Single-precision floats of coordinates up to about 2000 mm carry about
/// 1e-4 mm of rounding; 1e-3 mm covers it.
constexpr double kFloatRounding_mm = 1e-3;

/// Same NaN pattern and coordinates within `tol` (0 = identical).
void expectSamePoints(const C3dFile& a, const C3dFile& b, double tol) {
    ASSERT_EQ(a.points.size(), b.points.size());
    double worst = 0;
    for (std::size_t m = 0; m < a.points.size(); ++m) {
        ASSERT_EQ(a.points[m].cols(), b.points[m].cols());
        for (Eigen::Index f = 0; f < a.points[m].cols(); ++f) {
            const bool missingA = a.points[m].col(f).hasNaN();
            const bool missingB = b.points[m].col(f).hasNaN();
            ASSERT_EQ(missingA, missingB) << a.labels[m] << " frame " << f << " in " << a.sourceFile
                                          << " vs " << b.sourceFile;
            if (missingA) continue;
            worst =
                std::max(worst, (a.points[m].col(f) - b.points[m].col(f)).cwiseAbs().maxCoeff());
        }
    }
    EXPECT_LE(worst, tol) << a.sourceFile << " vs " << b.sourceFile;
}

/// Checks the common facts of one recording stored six ways; `files[1]`
/// must be a float file, the reference for the integer ones.
void checkSampleSet(const std::string& folder, const std::vector<SampleFile>& files,
                    std::size_t labelCount, int frameCount, double scaleMagnitude,
                    const std::vector<std::string>& firstLabels) {
    std::vector<C3dFile> read;
    for (const SampleFile& s : files) {
        SCOPED_TRACE(s.name);
        read.push_back(readC3dFile(dataPath(folder + "/" + s.name)));
        const C3dFile& c = read.back();
        EXPECT_EQ(c.processor, s.processor);
        EXPECT_EQ(c.isFloat, s.isFloat);
        EXPECT_EQ(c.labels.size(), labelCount);
        EXPECT_EQ(c.frameCount(), frameCount);
        EXPECT_EQ(c.firstFrame, 1);
        EXPECT_DOUBLE_EQ(c.rate_hz, 50.0);
        EXPECT_EQ(c.units, "mm");
        EXPECT_NEAR(std::abs(c.scale), scaleMagnitude, 1e-7);
        EXPECT_EQ(c.scale < 0, s.isFloat);
        EXPECT_DOUBLE_EQ(c.analogRate_hz, 200.0);
        EXPECT_EQ(c.analogSamplesPerFrame(), 4);
        EXPECT_EQ(c.analog.rows(), 16);
        EXPECT_EQ(c.events.size(), s.eventCount);
        for (std::size_t m = 0; m < firstLabels.size(); ++m) EXPECT_EQ(c.labels[m], firstLabels[m]);
        for (const std::string& label : c.labels) {
            EXPECT_FALSE(label.empty());
            EXPECT_NE(label.back(), ' ');
        }
    }
    const C3dFile& ref = read.front();
    const C3dFile& floatRef = read.at(1);
    ASSERT_TRUE(floatRef.isFloat);
    for (std::size_t k = 0; k < read.size(); ++k) {
        SCOPED_TRACE(files[k].name);
        const C3dFile& c = read[k];
        EXPECT_EQ(c.labels, ref.labels);
        EXPECT_EQ(c.descriptions, ref.descriptions);
        for (std::size_t e = 0; e < std::min(c.events.size(), ref.events.size()); ++e) {
            EXPECT_EQ(c.events[e].label, ref.events[e].label);
            EXPECT_NEAR(c.events[e].time_s, ref.events[e].time_s, 1e-6);
        }
        if (files[k].identicalTo >= 0)
            expectSamePoints(read[static_cast<std::size_t>(files[k].identicalTo)], c, 0.0);
        const double steps = c.isFloat ? 0.0 : files[k].stepsFromFloat;
        expectSamePoints(floatRef, c, steps * std::abs(c.scale) + kFloatRounding_mm);
        // Int and float versions hold the same raw analog counts.
        EXPECT_EQ(c.analog, ref.analog);
    }
}

TEST(C3dSamples, Sample01SixFormatsAgree) {
    // Rounded integers; the same numbers on every processor.
    checkSampleSet("c3d/sample01",
                   {{"Eb015pi.c3d", C3dProcessor::Intel, false, 3, -1, 0.5},
                    {"Eb015pr.c3d", C3dProcessor::Intel, true, 3, -1, 0},
                    {"Eb015si.c3d", C3dProcessor::Mips, false, 3, 0, 0.5},
                    {"Eb015sr.c3d", C3dProcessor::Mips, true, 3, 1, 0},
                    {"Eb015vi.c3d", C3dProcessor::Dec, false, 3, 0, 0.5},
                    {"Eb015vr.c3d", C3dProcessor::Dec, true, 3, 1, 0}},
                   26, 450, 1.0 / 12, {"RFT1", "RFT2", "RFT3", "LFT1", "LFT2", "LFT3"});
}

TEST(C3dSamples, Sample02SixFormatsAgree) {
    // Facts of these files, checked on the raw bytes: the float files and
    // DEC_INT agree to 0.001 step, but pc_int and sgi_int store 59 of the 8928
    // coordinates one step closer to zero; DEC_INT's header lists 8 events
    // (no "EOF"), the others 9.
    checkSampleSet("c3d/sample02",
                   {{"pc_int.c3d", C3dProcessor::Intel, false, 9, -1, 1.0},
                    {"pc_real.c3d", C3dProcessor::Intel, true, 9, -1, 0},
                    {"sgi_int.c3d", C3dProcessor::Mips, false, 9, 0, 1.0},
                    {"sgi_real.c3d", C3dProcessor::Mips, true, 9, 1, 0},
                    {"DEC_INT.C3D", C3dProcessor::Dec, false, 8, -1, 0.5},
                    {"Dec_real.c3d", C3dProcessor::Dec, true, 9, 1, 0}},
                   36, 89, 0.28118187, {"RFT1", "RFT2", "RFT3", "RSK1"});
}

TEST(C3dSamples, HeaderEventsAndParametersAreDecoded) {
    for (const char* name : {"Eb015pi.c3d", "Eb015sr.c3d", "Eb015vr.c3d"}) {
        SCOPED_TRACE(name);
        const C3dFile c = readC3dFile(dataPath(std::string("c3d/sample01/") + name));
        ASSERT_EQ(c.events.size(), 3u);
        EXPECT_EQ(c.events[0].label, "RIC");
        EXPECT_EQ(c.events[1].label, "RHS");
        EXPECT_EQ(c.events[2].label, "RTO");
        EXPECT_NEAR(c.events[0].time_s, 2.72, 1e-6);
        EXPECT_NEAR(c.events[1].time_s, 5.40, 1e-6);
        EXPECT_NEAR(c.events[2].time_s, 7.32, 1e-6);
        EXPECT_TRUE(c.events[0].fromHeader);
        const C3dParameter* subjectName = c.findParameter("subject", "name");
        ASSERT_NE(subjectName, nullptr);
        ASSERT_EQ(subjectName->strings.size(), 1u);
        EXPECT_EQ(subjectName->strings[0], "elizabeth baumgartner");
        const C3dParameter* weight = c.findParameter("SUBJECT", "WEIGHT");
        ASSERT_NE(weight, nullptr);
        EXPECT_NEAR(weight->numbers.at(0), 82.7, 1e-4);
        const C3dParameter* offsets = c.findParameter("ANALOG", "OFFSET");
        ASSERT_NE(offsets, nullptr);
        EXPECT_EQ(offsets->dims, std::vector<int>{32});
        EXPECT_EQ(offsets->numbers.at(31), 2048);
    }
}

TEST(C3dSamples, TrialIsInMetresWithFrameTimes) {
    const std::string path = dataPath("c3d/sample01/Eb015pr.c3d");
    const C3dFile file = readC3dFile(path);
    const MarkerTrial trial = readC3dTrial(path, TrialReadOptions{});
    EXPECT_EQ(trial.sourceFile, path);
    EXPECT_EQ(trial.fileUnit, LengthUnit::Millimetre);
    ASSERT_EQ(trial.markerCount(), 26);
    ASSERT_EQ(trial.frameCount(), 450);
    EXPECT_DOUBLE_EQ(trial.time_s[0], 0.0);
    EXPECT_DOUBLE_EQ(trial.time_s[449], 449 / 50.0);
    EXPECT_EQ(trial.labels, file.labels);
    long missing = 0;
    for (int m = 0; m < trial.markerCount(); ++m) {
        for (int f = 0; f < trial.frameCount(); ++f) {
            const Eigen::Vector3d p = trial.positions[static_cast<std::size_t>(m)].col(f);
            const Eigen::Vector3d q = file.points[static_cast<std::size_t>(m)].col(f);
            if (q.hasNaN()) {
                EXPECT_TRUE(p.array().isNaN().all());
                ++missing;
                continue;
            }
            EXPECT_NEAR((p - q * 1e-3).norm(), 0.0, 1e-12);
            EXPECT_LT(p.norm(), 10.0);  // a lab is smaller than 10 m
        }
    }
    // The recording has gaps, and they are NaN rather than zero.
    EXPECT_GT(missing, 0);
    EXPECT_LT(missing, 26L * 450);
}

TEST(C3dSamples, UnitDisagreeingWithSetupNamesBothUnits) {
    const std::string path = dataPath("c3d/sample01/Eb015pi.c3d");
    TrialReadOptions options;
    options.unit = LengthUnit::Metre;
    options.unitSource = "setup";
    expectError([&] { readC3dTrial(path, options); },
                {path, "'mm'", "'m'", "setup", "POINT:UNITS"});
    options.unit = LengthUnit::Millimetre;
    EXPECT_EQ(readC3dTrial(path, options).markerCount(), 26);
}

// ---- a Vicon file with Plug-in Gait outputs ---------------------------------

// The 12 labels of POINT:ANGLES in FunctionalStatic.c3d, and the units of
// POINT:ANGLE_UNITS and ANALOG:UNITS, as a byte-level reading of its
// parameter section lists them (tests/data/vicon/SOURCE.md).
const std::vector<std::string> kViconAngles = {
    "LHipAngles",    "LKneeAngles",   "LAnkleAngles",        "LAbsAnkleAngle",
    "RHipAngles",    "RKneeAngles",   "RAnkleAngles",        "RAbsAnkleAngle",
    "LPelvisAngles", "RPelvisAngles", "LFootProgressAngles", "RFootProgressAngles"};

TEST(C3dVicon, ModelOutputsAreTypedWithTheirUnitsAndAreNotMarkers) {
    const std::string path = dataPath("vicon/FunctionalStatic.c3d");
    const C3dFile file = readC3dFile(path);
    ASSERT_EQ(file.pointTypes.size(), file.labels.size());
    long angles = 0;
    for (std::size_t m = 0; m < file.labels.size(); ++m) {
        const bool isAngle = std::find(kViconAngles.begin(), kViconAngles.end(), file.labels[m]) !=
                             kViconAngles.end();
        EXPECT_EQ(file.pointTypes[m], isAngle ? "ANGLES" : "") << file.labels[m];
        EXPECT_EQ(file.pointUnits[m], isAngle ? "deg" : "mm") << file.labels[m];
        angles += isAngle ? 1 : 0;
    }
    EXPECT_EQ(angles, 12);
    ASSERT_EQ(file.analogUnits.size(), 36u);
    EXPECT_EQ(file.analogUnits[0], "N");    // PF1Fx
    EXPECT_EQ(file.analogUnits[3], "Nmm");  // PF1Mx
    EXPECT_EQ(file.analogUnits[18], "V");   // EMG1

    // The trial holds the markers only; the angles are named as what they are.
    const MarkerTrial trial = readTrial(path, TrialReadOptions{});
    EXPECT_EQ(trial.markerCount(), file.pointCount() - 12);
    EXPECT_GE(trial.findMarker("LKNE"), 0);
    EXPECT_EQ(trial.findMarker("LKneeAngles"), -1);
    ASSERT_EQ(trial.nonMarkerPoints.size(), 12u);
    EXPECT_EQ(trial.nonMarkerPoints[1].label, "LKneeAngles");
    EXPECT_EQ(trial.nonMarkerPoints[1].type, "POINT:ANGLES");

    const std::vector<C3dChannelGroup> groups = listC3dNonMarkerChannels(file);
    ASSERT_EQ(groups.size(), 2u);
    EXPECT_EQ(groups[0].name, "ANGLES");
    EXPECT_EQ(groups[0].labels, kViconAngles);
    EXPECT_EQ(groups[0].units, std::vector<std::string>(12, "deg"));
    EXPECT_EQ(groups[1].name, "ANALOG");
    EXPECT_EQ(groups[1].labels.size(), 36u);
    EXPECT_EQ(groups[1].labels[35], "RightFootSwitch");
}

// ---- files written by the suite ------------------------------------------

/// Random trial: float-representable coordinates, about 10 % missing,
/// residuals on the 0.5 grid of the scale, analog and events.
C3dFile makeRandomFile(std::mt19937_64& rng, std::size_t points, int frames) {
    std::uniform_real_distribution<float> coordinate(-2000.f, 2000.f);
    std::uniform_int_distribution<int> step(0, 255);
    std::bernoulli_distribution isMissing(0.1);
    C3dFile c;
    c.scale = -0.5;
    c.rate_hz = 120;
    c.firstFrame = 5;
    c.lastFrame = c.firstFrame + frames - 1;
    c.units = "mm";
    for (std::size_t m = 0; m < points; ++m) {
        c.labels.push_back("M" + std::to_string(m));
        c.labelSubjects.push_back("Ann");
        c.descriptions.push_back(m % 3 == 0 ? "" : "marker " + std::to_string(m));
        Eigen::Matrix3Xd p(3, frames);
        Eigen::RowVectorXd r(frames);
        for (int f = 0; f < frames; ++f) {
            if (isMissing(rng)) {
                p.col(f).setConstant(test::kNaN);
                r(f) = -1;
            } else {
                for (int k = 0; k < 3; ++k) p(k, f) = coordinate(rng);
                r(f) = 0.5 * step(rng);
            }
        }
        c.points.push_back(p);
        c.residuals.push_back(r);
    }
    c.subject = "Ann";
    c.analogRate_hz = 480;
    c.analog.resize(3, frames * 4);
    for (Eigen::Index k = 0; k < c.analog.size(); ++k) c.analog(k) = coordinate(rng);
    c.analogLabels = {"FX", "FY", "EMG1"};
    for (int e = 0; e < 20; ++e)
        c.events.push_back({e % 2 ? "Foot Strike" : "Foot Off", e % 3 ? "Left" : "Right",
                            static_cast<double>(static_cast<float>(0.05 + 0.1 * e)), false});
    return c;
}

TEST(C3dWriter, RandomFileRoundTripsExactly) {
    std::mt19937_64 rng(20240613);
    // 300 points: the labels spill into POINT:LABELS2.
    const C3dFile written = makeRandomFile(rng, 300, 37);
    const std::string path = makeTestDir() + "/random.c3d";
    writeC3dFile(path, written);
    const C3dFile read = readC3dFile(path);
    EXPECT_EQ(read.processor, C3dProcessor::Intel);
    EXPECT_TRUE(read.isFloat);
    EXPECT_DOUBLE_EQ(read.scale, -0.5);
    EXPECT_DOUBLE_EQ(read.rate_hz, 120);
    EXPECT_EQ(read.firstFrame, 5);
    EXPECT_EQ(read.lastFrame, written.lastFrame);
    EXPECT_EQ(read.units, "mm");
    EXPECT_EQ(read.labels, written.labels);
    EXPECT_EQ(read.labelSubjects, written.labelSubjects);
    EXPECT_EQ(read.subject, "Ann");
    EXPECT_EQ(read.descriptions, written.descriptions);
    ASSERT_NE(read.findParameter("POINT", "LABELS2"), nullptr);
    ASSERT_EQ(read.points.size(), written.points.size());
    for (std::size_t m = 0; m < read.points.size(); ++m) {
        SCOPED_TRACE(written.labels[m]);
        ASSERT_EQ(read.points[m].cols(), written.points[m].cols());
        for (Eigen::Index f = 0; f < read.points[m].cols(); ++f) {
            if (written.points[m].col(f).hasNaN()) {
                EXPECT_TRUE(read.points[m].col(f).array().isNaN().all());
            } else {
                EXPECT_EQ(read.points[m].col(f), written.points[m].col(f));
            }
            EXPECT_EQ(read.residuals[m](f), written.residuals[m](f));
        }
    }
    EXPECT_DOUBLE_EQ(read.analogRate_hz, 480);
    EXPECT_EQ(read.analogSamplesPerFrame(), 4);
    EXPECT_EQ(read.analog, written.analog);
    EXPECT_EQ(read.analogLabels, written.analogLabels);
    ASSERT_EQ(read.events.size(), written.events.size());
    for (std::size_t e = 0; e < read.events.size(); ++e) {
        EXPECT_EQ(read.events[e].label, written.events[e].label);
        EXPECT_EQ(read.events[e].context, written.events[e].context);
        EXPECT_EQ(read.events[e].time_s, written.events[e].time_s);
        EXPECT_FALSE(read.events[e].fromHeader);
    }

    // As a trial: prefixes gone, metres, times from the first frame number.
    const MarkerTrial trial = readC3dTrial(path, TrialReadOptions{});
    ASSERT_EQ(trial.markerCount(), 300);
    EXPECT_EQ(trial.labels[299], "M299");
    ASSERT_EQ(trial.frameCount(), 37);
    EXPECT_DOUBLE_EQ(trial.time_s[0], 4 / 120.0);
    EXPECT_DOUBLE_EQ(trial.time_s[36], 40 / 120.0);
    for (std::size_t m = 0; m < 300; m += 37) {
        for (Eigen::Index f = 0; f < 37; ++f) {
            if (written.points[m].col(f).hasNaN()) continue;
            EXPECT_EQ(trial.positions[m].col(f), written.points[m].col(f) * 1e-3);
        }
    }
}

TEST(C3dWriter, ExactZeroIsReadAsMissing) {
    std::mt19937_64 rng(7);
    C3dFile c = makeRandomFile(rng, 2, 3);
    c.points[0].col(1).setZero();
    c.residuals[0](1) = 1.0;  // even with a valid residual word
    c.points[1].col(2) << 0, 0, 1;
    c.residuals[1](2) = 0;
    const std::string path = makeTestDir() + "/zero.c3d";
    writeC3dFile(path, c);
    const C3dFile read = readC3dFile(path);
    EXPECT_TRUE(read.points[0].col(1).array().isNaN().all());
    EXPECT_EQ(read.residuals[0](1), -1);
    EXPECT_EQ(read.points[1].col(2), Eigen::Vector3d(0, 0, 1));
}

TEST(C3dWriter, DuplicateLabelsNameBothPoints) {
    std::mt19937_64 rng(8);
    C3dFile c = makeRandomFile(rng, 5, 2);
    c.labels[3] = "M1";
    const std::string path = makeTestDir() + "/duplicate.c3d";
    writeC3dFile(path, c);
    EXPECT_EQ(readC3dFile(path).labels[3], "M1");  // the raw reader keeps them
    expectError([&] { readC3dTrial(path, TrialReadOptions{}); }, {path, "points 2 and 4", "'M1'"});
}

TEST(C3dWriter, SeveralSubjectsKeepTheirPrefixes) {
    std::mt19937_64 rng(9);
    C3dFile c = makeRandomFile(rng, 4, 2);
    c.labels = {"LASI", "RASI", "LASI", "RASI"};
    c.labelSubjects = {"Ann", "Ann", "Bob", "Bob"};
    const std::string path = makeTestDir() + "/two.c3d";
    writeC3dFile(path, c);
    const C3dFile read = readC3dFile(path);
    EXPECT_EQ(read.labels, c.labels);
    EXPECT_EQ(read.subject, "Ann");
    const MarkerTrial trial = readC3dTrial(path, TrialReadOptions{});
    EXPECT_EQ(trial.labels,
              (std::vector<std::string>{"Ann:LASI", "Ann:RASI", "Bob:LASI", "Bob:RASI"}));
}

TEST(C3dWriter, MissingUnitComesFromOptions) {
    std::mt19937_64 rng(10);
    C3dFile c = makeRandomFile(rng, 2, 2);
    c.units = "";
    const std::string dir = makeTestDir();
    writeC3dFile(dir + "/nounit.c3d", c);
    expectError([&] { readC3dTrial(dir + "/nounit.c3d", TrialReadOptions{}); },
                {dir + "/nounit.c3d", "POINT:UNITS"});
    TrialReadOptions options;
    options.unit = LengthUnit::Centimetre;
    options.unitSource = "--units";
    const MarkerTrial trial = readC3dTrial(dir + "/nounit.c3d", options);
    EXPECT_EQ(trial.fileUnit, LengthUnit::Centimetre);
    EXPECT_EQ(trial.unitSource, "--units");
    c.units = "furlong";
    writeC3dFile(dir + "/furlong.c3d", c);
    expectError([&] { readC3dTrial(dir + "/furlong.c3d", options); }, {"furlong", "POINT:UNITS"});
}

// ---- damaged files --------------------------------------------------------

/// A small written file and the location of its parameters.
struct Damageable {
    std::string dir, path;
    std::vector<std::uint8_t> bytes;
    C3dFile file;
};

Damageable makeDamageable(const std::string& dir) {
    std::mt19937_64 rng(11);
    Damageable d;
    d.dir = dir;
    d.path = dir + "/good.c3d";
    writeC3dFile(d.path, makeRandomFile(rng, 4, 6));
    d.bytes = readBytes(d.path);
    d.file = readC3dFile(d.path);
    return d;
}

TEST(C3dDamage, SpecificProblemsNameTheirPlace) {
    const Damageable d = makeDamageable(makeTestDir());
    const auto withBytes = [&](const std::string& name, const std::vector<std::uint8_t>& bytes) {
        const std::string path = d.dir + "/" + name + ".c3d";
        writeBytes(path, bytes);
        return path;
    };
    const auto read = [](const std::string& path) { return [path] { readC3dFile(path); }; };

    std::vector<std::uint8_t> b = d.bytes;
    b[512 + 3] = 99;
    std::string path = withBytes("processor", b);
    expectError(read(path), {path, "parameter section", "processor byte is 99", "84"});

    b = d.bytes;
    b[1] = 0x51;
    path = withBytes("key", b);
    expectError(read(path), {path, "not a C3D file"});

    b = d.bytes;
    putFloatLe(b, d.file.findParameter("POINT", "RATE")->dataOffset, 0.f);
    path = withBytes("rate", b);
    expectError(read(path), {path, "POINT:RATE", "is 0"});

    b = d.bytes;  // five points promised, four labels stored
    putI16Le(b, 2, 5);
    putI16Le(b, d.file.findParameter("POINT", "USED")->dataOffset, 5);
    path = withBytes("used", b);
    expectError(read(path), {path, "POINT:LABELS", "holds 4 labels", "at least 5"});

    b = d.bytes;  // header and POINT:USED disagree
    putI16Le(b, 2, 3);
    path = withBytes("used_header", b);
    expectError(read(path), {path, "POINT:USED", "header"});

    b = d.bytes;  // first entry (group POINT) offset: name length 5 at byte 516
    putI16Le(b, 512 + 4 + 2 + 5, 0x7fff);
    path = withBytes("offset", b);
    expectError(read(path), {path, "offset to the next entry", "past the end"});

    b = d.bytes;
    putI16Le(b, d.file.findParameter("POINT", "FRAMES")->dataOffset, 9);
    path = withBytes("frames", b);
    expectError(read(path), {path, "POINT:FRAMES", "9"});

    b = d.bytes;  // a parameter whose data runs out of the section
    b.at(d.file.findParameter("POINT", "LABELS")->dataOffset - 1) = 250;
    path = withBytes("dims", b);
    expectError(read(path), {path, "LABELS"});

    expectError(read(d.dir + "/absent.c3d"), {d.dir + "/absent.c3d", "cannot open"});
}

TEST(C3dDamage, TruncatedCopiesThrowErrorNamingTheFile) {
    const std::string dir = makeTestDir();
    for (const std::string& source :
         {dataPath("c3d/sample01/Eb015vi.c3d"), dataPath("c3d/sample02/sgi_real.c3d")}) {
        const std::vector<std::uint8_t> bytes = readBytes(source);
        ASSERT_GT(bytes.size(), 3072u) << "sample file missing or short: " << source;
        const C3dFile full = readC3dFile(source);
        std::vector<std::size_t> cuts;
        for (std::size_t cut = 0; cut < 3072; cut += 97) cuts.push_back(cut);
        // A dozen cuts inside the frames (which start at block 11 or 13), all
        // short of the last frame's end.
        const std::size_t firstCut = 512 * 20;
        for (int k = 0; k < 12; ++k)
            cuts.push_back(firstCut +
                           (bytes.size() - 1024 - firstCut) * static_cast<std::size_t>(k) / 12);
        for (std::size_t cut : cuts) {
            SCOPED_TRACE("cut at " + std::to_string(cut));
            const std::string path = dir + "/cut" + std::to_string(cut) + ".c3d";
            writeBytes(path, std::vector<std::uint8_t>(bytes.begin(),
                                                       bytes.begin() + static_cast<long>(cut)));
            expectError([&] { readC3dFile(path); }, {path, "truncated"});
            EXPECT_FALSE(readOrReject(path));
        }
        EXPECT_GT(full.frameCount(), 0);
    }
}

TEST(C3dDamage, CorruptedCopiesNeverCrash) {
    const std::string dir = makeTestDir();
    const std::vector<std::string> sources = {dataPath("c3d/sample01/Eb015pi.c3d"),
                                              dataPath("c3d/sample02/Dec_real.c3d"),
                                              dataPath("c3d/sample02/sgi_int.c3d")};
    // The flips below index into the bytes: a missing or short source must
    // stop the test here, not write outside an empty vector.
    std::vector<std::vector<std::uint8_t>> originals;
    for (const std::string& source : sources) {
        originals.push_back(readBytes(source));
        ASSERT_GE(originals.back().size(), 7168u) << "sample file missing or short: " << source;
    }
    std::mt19937_64 rng(424242);
    int accepted = 0, rejected = 0;
    for (int variant = 0; variant < 200; ++variant) {
        std::vector<std::uint8_t> bytes = originals[static_cast<std::size_t>(variant) % 3];
        // Most flips land in the header and parameters, where they matter.
        const std::size_t span = variant % 4 == 0 ? bytes.size() : 7168;
        std::uniform_int_distribution<std::size_t> where(0, span - 1);
        std::uniform_int_distribution<int> flips(1, 12), value(0, 255);
        const int count = flips(rng);
        for (int k = 0; k < count; ++k) bytes[where(rng)] = static_cast<std::uint8_t>(value(rng));
        const std::string path = dir + "/variant" + std::to_string(variant) + ".c3d";
        writeBytes(path, bytes);
        SCOPED_TRACE(path);
        (readOrReject(path) ? accepted : rejected) += 1;
    }
    std::cout << "corrupted copies: " << accepted << " read, " << rejected << " rejected\n";
    EXPECT_GT(rejected, 0);
}

TEST(C3dTrial, NumericParametersReachTheTrialAndItsStaticMean) {
    // Values of the Vicon static trial's PROCESSING group, read from its bytes
    // (DEC floats) independently of this reader.
    const MarkerTrial trial = readC3dTrial(dataPath("vicon/FunctionalStatic.c3d"), {});
    const std::vector<double>* leg = trial.findParameter("PROCESSING:RLegLength");
    ASSERT_NE(leg, nullptr);
    EXPECT_EQ(*leg, std::vector<double>{880.0});
    const MarkerTrial mean = calcStaticMean(trial);
    const std::vector<double>* diameter = mean.findParameter("processing:marker diameter");
    ASSERT_NE(diameter, nullptr);
    EXPECT_EQ(*diameter, std::vector<double>{14.0});
    const std::vector<double>* asis = mean.findParameter("PROCESSING:InterAsisDistance");
    ASSERT_NE(asis, nullptr);
    EXPECT_NEAR(asis->at(0), 254.13670349121094, 1e-9);
    EXPECT_EQ(mean.findParameter("PROCESSING:RTibialTorsion"), nullptr);
    // Character parameters are not numbers and stay out.
    EXPECT_EQ(mean.findParameter("POINT:LABELS"), nullptr);
}

}  // namespace
}  // namespace jointkin
