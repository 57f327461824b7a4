// The jointkin command-line tool, run as a separate process: exit codes, help,
// a full run on the bundled example, and runs on .trc trials written here with
// known defects (a missing marker, gaps, a collinear cluster, bad units).
//
// The HDF5 output of the defect runs is read with h5py through /usr/bin/python3,
// because this test does not link HDF5 (the library keeps it private).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "jointkin/version.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace jointkin {
namespace {

using jointkin::test::kNaN;
const double kDegPerRad = 180 / SimTK::Pi;
const char* const kPython = "/usr/bin/python3";
/// Marker coordinates go through the .trc with 9 decimals of a millimetre:
/// over a 100 mm cluster that moves an axis by ~1e-11 rad.
constexpr double kTrcRounding_deg = 1e-6;

// Exit codes of the tool (plugin/cli/commands.h).
constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

using jointkin::test::kStaticMarkers_mm;
using jointkin::test::NamedPoint;

const std::vector<std::string> kClusterMarkers = {"T1", "T2", "T3", "S1", "S2", "S3"};
constexpr int kDynamicFrames = 8;

SimTK::Vec3 findStaticMarker_mm(const std::string& name) {
    for (const NamedPoint& p : kStaticMarkers_mm)
        if (name == p.name) return SimTK::Vec3(p.x_mm, p.y_mm, p.z_mm);
    ADD_FAILURE() << "no static marker " << name;
    return SimTK::Vec3(kNaN);
}

constexpr double kFlexionPerFrame_deg = 8;

// The thigh's flexion axis in the static posture, computed by hand from the
// model's definition (knee_right.xml): z = unit(ASIS - KJC), x = the
// epicondyle direction MED_KNEE -> LAT_KNEE made orthogonal to z.
SimTK::UnitVec3 calcThighFlexionAxis() {
    const SimTK::Vec3 kjc = (findStaticMarker_mm("LAT_KNEE") + findStaticMarker_mm("MED_KNEE")) / 2;
    const SimTK::UnitVec3 z(findStaticMarker_mm("ASIS") - kjc);
    const SimTK::Vec3 d = findStaticMarker_mm("LAT_KNEE") - findStaticMarker_mm("MED_KNEE");
    return SimTK::UnitVec3(d - SimTK::dot(d, z) * z);
}

// Frame f of the synthetic dynamic trial: the leg turns 2 deg per frame about a
// tilted axis and shifts; the shank also turns by -8 deg per frame about the
// thigh's flexion axis through the knee centre. The knee's rotation is then
// Rx(-8 deg f) times the static one: Grood-Suntay flexion grows by exactly
// 8 deg per frame while adduction and internal rotation keep their static
// values. Returns where marker `name` is, mm.
SimTK::Vec3 calcMarker_mm(const std::string& name, int f) {
    const SimTK::Transform X_thigh(
        SimTK::Rotation(2.0 * f / kDegPerRad, SimTK::UnitVec3(0.2, 0.3, 1)),
        SimTK::Vec3(5.0 * f, -10.0 * f, 2.0 * f));
    const SimTK::Vec3 p = findStaticMarker_mm(name);
    if (name[0] == 'T') return X_thigh * p;
    const SimTK::Vec3 kjc = (findStaticMarker_mm("LAT_KNEE") + findStaticMarker_mm("MED_KNEE")) / 2;
    const SimTK::Rotation R_flex(-kFlexionPerFrame_deg * f / kDegPerRad, calcThighFlexionAxis());
    const SimTK::Transform X_flex(R_flex, kjc - R_flex * kjc);  // fixes the knee centre
    return X_thigh * (X_flex * p);
}

/// One row per frame: x, y, z of each marker in order; NaN is written blank.
using TrcRows = std::vector<std::vector<double>>;

/// A tab-separated OpenSim .trc: five header lines, a blank line, the rows.
std::string makeTrcText(const std::vector<std::string>& markers, const std::string& units,
                        const TrcRows& rows) {
    std::ostringstream out;
    out << "PathFileType\t4\t(X/Y/Z)\ttrial.trc\n"
        << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
           "OrigDataStartFrame\tOrigNumFrames\n"
        << "100\t100\t" << rows.size() << "\t" << markers.size() << "\t" << units << "\t100\t1\t"
        << rows.size() << "\n";
    out << "Frame#\tTime";
    for (const std::string& m : markers) out << "\t" << m << "\t\t";
    out << "\n\t";
    for (size_t m = 1; m <= markers.size(); ++m) out << "\tX" << m << "\tY" << m << "\tZ" << m;
    out << "\n\n";
    for (size_t f = 0; f < rows.size(); ++f) {
        char time[32];
        std::snprintf(time, sizeof time, "%.2f", 0.01 * static_cast<double>(f));
        out << f + 1 << "\t" << time;
        for (double v : rows[f]) {
            out << "\t";
            if (std::isnan(v)) continue;
            char value[64];
            std::snprintf(value, sizeof value, "%.9f", v);
            out << value;
        }
        out << "\n";
    }
    return out.str();
}

/// Rows of the synthetic dynamic trial for `markers`, scaled from mm by `scale`.
TrcRows makeDynamicRows(const std::vector<std::string>& markers, double scale = 1) {
    TrcRows rows(kDynamicFrames);
    for (int f = 0; f < kDynamicFrames; ++f)
        for (const std::string& m : markers) {
            const SimTK::Vec3 p = calcMarker_mm(m, f) * scale;
            rows[f].insert(rows[f].end(), {p[0], p[1], p[2]});
        }
    return rows;
}

/// Column of coordinate `axis` of marker `name` in a row.
size_t findColumn(const std::vector<std::string>& markers, const std::string& name, int axis) {
    for (size_t m = 0; m < markers.size(); ++m)
        if (markers[m] == name) return 3 * m + static_cast<size_t>(axis);
    ADD_FAILURE() << "no marker " << name;
    return 0;
}

/// Writes the document's static posture as a one-frame .trc in `units`.
std::string writeStaticTrc(const std::string& dir, const std::string& units = "mm") {
    const double scale = units == "m" ? 1e-3 : 1;
    std::vector<std::string> names;
    TrcRows rows(1);
    for (const NamedPoint& p : kStaticMarkers_mm) {
        names.push_back(p.name);
        rows[0].insert(rows[0].end(), {p.x_mm * scale, p.y_mm * scale, p.z_mm * scale});
    }
    const std::string path = dir + "/static.trc";
    test::writeTextFile(path, makeTrcText(names, units, rows));
    return path;
}

std::string writeTrc(const std::string& path, const std::vector<std::string>& markers,
                     const std::string& units, const TrcRows& rows) {
    test::writeTextFile(path, makeTrcText(markers, units, rows));
    return path;
}

std::string getModelPath() {
    return test::sourcePath("models/knee_right.xml");
}

test::CliResult runJointkin(const std::string& staticPath, const std::string& trialPath,
                            const std::string& outPath,
                            const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"run",     "--model", getModelPath(), "--static", staticPath,
                                     "--trial", trialPath, "--out",        outPath};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runCli(args);
}

::testing::AssertionResult contains(const std::string& text, const std::string& piece) {
    if (text.find(piece) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "'" << piece << "' is not in:\n" << text;
}

/// Entries of `dir` (recursively) whose name holds ".h5": outputs or partials.
std::vector<std::string> findOutputFiles(const std::string& dir) {
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir))
        if (e.path().filename().string().find(".h5") != std::string::npos)
            names.push_back(e.path().string());
    return names;
}

/// Per-frame uint8 datasets of trial `trial` in `h5Path`, read with h5py:
/// joints/knee/valid, joints/knee/flags, segments/thigh/flags,
/// segments/shank/flags (in this order).
struct FrameDatasets {
    std::vector<int> valid, kneeFlags, thighFlags, shankFlags;
};

std::vector<int> parseInts(const std::string& line) {
    std::istringstream in(line);
    std::vector<int> values;
    for (int v; in >> v;) values.push_back(v);
    return values;
}

FrameDatasets readFrameDatasets(const std::string& dir, const std::string& h5Path,
                                const std::string& trial) {
    const std::string script = dir + "/read_frames.py", out = dir + "/read_frames.txt",
                      err = dir + "/read_frames.err";
    test::writeTextFile(script,
                        "import sys, h5py\n"
                        "with h5py.File(sys.argv[1], 'r') as f:\n"
                        "    g = f['subjects/subject01/trials/' + sys.argv[2]]\n"
                        "    for name in ('joints/knee/valid', 'joints/knee/flags',\n"
                        "                 'segments/thigh/flags', 'segments/shank/flags'):\n"
                        "        print(' '.join(str(int(v)) for v in g[name][()]))\n");
    const std::string command = std::string(kPython) + " '" + script + "' '" + h5Path + "' '" +
                                trial + "' > '" + out + "' 2> '" + err + "'";
    const int status = std::system(command.c_str());
    FrameDatasets result;
    if (status != 0) {
        ADD_FAILURE() << command << " failed:\n" << test::readTextFile(err);
        return result;
    }
    std::istringstream lines(test::readTextFile(out));
    std::string line;
    for (std::vector<int>* values :
         {&result.valid, &result.kneeFlags, &result.thighFlags, &result.shankFlags}) {
        std::getline(lines, line);
        *values = parseInts(line);
    }
    return result;
}

/// An angle dataset of joint knee of trial `trial` (N x 3, flattened) and its
/// `units` attribute, read with h5py.
struct AngleDataset {
    std::vector<double> values;
    std::string units;
};

AngleDataset readAngleDataset(const std::string& dir, const std::string& h5Path,
                              const std::string& trial, const std::string& set) {
    const std::string script = dir + "/read_angles.py", out = dir + "/read_angles.txt",
                      err = dir + "/read_angles.err";
    test::writeTextFile(script,
                        "import sys, h5py\n"
                        "with h5py.File(sys.argv[1], 'r') as f:\n"
                        "    d = f['subjects/subject01/trials/' + sys.argv[2] + '/joints/knee/' +\n"
                        "          sys.argv[3]]\n"
                        "    u = d.attrs['units']\n"
                        "    print(u.decode() if isinstance(u, bytes) else u)\n"
                        "    print(' '.join(repr(float(v)) for v in d[()].ravel()))\n");
    const std::string command = std::string(kPython) + " '" + script + "' '" + h5Path + "' '" +
                                trial + "' '" + set + "' > '" + out + "' 2> '" + err + "'";
    AngleDataset result;
    if (std::system(command.c_str()) != 0) {
        ADD_FAILURE() << command << " failed:\n" << test::readTextFile(err);
        return result;
    }
    std::istringstream lines(test::readTextFile(out));
    std::string line;
    std::getline(lines, result.units);
    std::getline(lines, line);
    std::istringstream numbers(line);
    for (std::string v; numbers >> v;) result.values.push_back(std::stod(v));
    return result;
}

// ---------------------------------------------------------------------------
// Exit codes and help.

TEST(Cli, HelpExitsZeroAndPrintsUsage) {
    const test::CliResult r = test::runCli({"--help"});
    EXPECT_EQ(r.exitCode, kExitOk);
    EXPECT_TRUE(contains(r.out, "usage: jointkin"));
    EXPECT_TRUE(contains(r.out, "run"));
}

TEST(Cli, HelpListsEveryExitStatusAndNoMissingDocument) {
    const test::CliResult r = test::runCli({"--help"});
    for (const char* status : {"0 when", "1 when", "2 on", "3 when"})
        EXPECT_TRUE(contains(r.out, status));
    EXPECT_FALSE(contains(r.out, "models/README.md"));
    for (const char* command : {"run", "inspect", "merge", "print-xml", "info"})
        EXPECT_TRUE(contains(r.out, std::string("  ") + command + " "));
}

TEST(Cli, RunHelpExitsZero) {
    const test::CliResult r = test::runCli({"run", "--help"});
    EXPECT_EQ(r.exitCode, kExitOk);
    EXPECT_TRUE(contains(r.out, "usage: jointkin run"));
}

TEST(Cli, RunHelpShowsBothFormsAndEveryTrialFormat) {
    const test::CliResult r = test::runCli({"run", "--help"});
    EXPECT_EQ(r.exitCode, kExitOk);
    EXPECT_TRUE(contains(r.out, "jointkin run SETUP.xml"));
    EXPECT_TRUE(contains(r.out, "jointkin run --model MODEL.xml --static STATIC --trial DYNAMIC"));
    for (const char* format : {".c3d", ".trc", ".csv", ".mat"})
        EXPECT_TRUE(contains(r.out, format));
    for (const char* option : {"--jobs", "--shard", "--redo", "--quiet", "--units", "--angle-units",
                               "--no-poses", "--subject"})
        EXPECT_TRUE(contains(r.out, option));
}

TEST(Cli, EverySubcommandHasHelp) {
    for (const char* command : {"run", "inspect", "merge", "print-xml", "info"}) {
        const test::CliResult r = test::runCli({command, "--help"});
        EXPECT_EQ(r.exitCode, kExitOk) << command;
        EXPECT_TRUE(contains(r.out, std::string("usage: jointkin ")));
        EXPECT_TRUE(contains(r.out, command));
        EXPECT_EQ(r.err, "") << command;
    }
}

TEST(Cli, UnknownOptionIsAUsageErrorNamingItOnEverySubcommand) {
    const std::vector<std::vector<std::string>> cases = {
        {"--bogus"},
        {"run", "--bogus"},
        {"run", "setup.xml", "--bogus"},
        {"inspect", "trial.trc", "--bogus"},
        {"merge", "-o", "out.h5", "--bogus", "in.h5"},
        {"print-xml", "--bogus", "JointkinSetup"},
        {"info", "--bogus"},
    };
    for (const std::vector<std::string>& args : cases) {
        const test::CliResult r = test::runCli(args);
        EXPECT_EQ(r.exitCode, kExitUsage) << args[0] << " " << r.err;
        EXPECT_TRUE(contains(r.err, "unknown option '--bogus'"));
        EXPECT_TRUE(contains(r.err, "--help"));
    }
}

TEST(Cli, MergeWithAnUnknownOptionIsAUsageErrorNotAMissingFile) {
    const std::string dir = test::makeTestDir();
    const test::CliResult r = test::runCli({"merge", "--bogus", dir + "/a.h5"});
    EXPECT_EQ(r.exitCode, kExitUsage);
    EXPECT_TRUE(contains(r.err, "jointkin merge: unknown option '--bogus'"));
    EXPECT_FALSE(contains(r.err, "cannot open")) << r.err;
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});
}

TEST(Cli, NumbersMustBeWholeNumbers) {
    // A usage error stops before the setup is read: it need not exist.
    const std::string setup = test::makeTestDir() + "/setup.xml";
    for (const std::vector<std::string>& args :
         std::vector<std::vector<std::string>>{{"--jobs", "2x"},
                                               {"--jobs", "0"},
                                               {"-j", "0x10"},
                                               {"--shard", "1/3x"},
                                               {"--shard", "4/3"}}) {
        const test::CliResult r = test::runCli({"run", setup, args[0], args[1]});
        EXPECT_EQ(r.exitCode, kExitUsage) << args[1];
        EXPECT_TRUE(contains(r.err, "jointkin run: "));
        EXPECT_TRUE(contains(r.err, "'" + args[1] + "'"));
    }
}

TEST(Cli, OptionWithoutItsValueIsAUsageErrorNamingIt) {
    const test::CliResult r = test::runCli({"inspect", "trial.trc", "--units"});
    EXPECT_EQ(r.exitCode, kExitUsage);
    EXPECT_TRUE(contains(r.err, "option --units needs a value"));
}

TEST(Cli, SetupAndCommandLineSubjectAreNotMixed) {
    const test::CliResult r =
        test::runCli({"run", test::makeTestDir() + "/setup.xml", "--units", "mm"});
    EXPECT_EQ(r.exitCode, kExitUsage);
    EXPECT_TRUE(contains(r.err, "--units"));
}

TEST(Cli, VersionExitsZeroAndPrintsTheVersion) {
    const test::CliResult r = test::runCli({"--version"});
    EXPECT_EQ(r.exitCode, kExitOk);
    EXPECT_EQ(r.out, std::string("jointkin ") + kVersion + "\n");
}

TEST(Cli, NoArgumentsIsAUsageError) {
    const test::CliResult r = test::runCli({});
    EXPECT_EQ(r.exitCode, kExitUsage);
    EXPECT_TRUE(contains(r.out + r.err, "usage: jointkin"));
}

TEST(Cli, UnknownCommandIsAUsageError) {
    const test::CliResult r = test::runCli({"frobnicate"});
    EXPECT_EQ(r.exitCode, kExitUsage);
    EXPECT_TRUE(contains(r.err, "frobnicate"));
}

TEST(Cli, RunWithoutOutIsAUsageError) {
    const test::CliResult r =
        test::runCli({"run", "--model", getModelPath(), "--static",
                      test::sourcePath("examples/static_trial.mat"), "--trial",
                      test::sourcePath("examples/jump_dynamic.mat")});
    EXPECT_EQ(r.exitCode, kExitUsage);
    EXPECT_TRUE(contains(r.err, "--out"));
}

TEST(Cli, RunWithUnknownOptionIsAUsageError) {
    const std::string dir = test::makeTestDir();
    const test::CliResult r =
        runJointkin(test::sourcePath("examples/static_trial.mat"),
                    test::sourcePath("examples/jump_dynamic.mat"), dir + "/out.h5", {"--fast"});
    EXPECT_EQ(r.exitCode, kExitUsage);
    EXPECT_TRUE(contains(r.err, "--fast"));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});
}

// ---------------------------------------------------------------------------
// Runs.

TEST(CliRun, BundledExample) {
    const std::string dir = test::makeTestDir();
    const std::string out = dir + "/jump.h5";
    const test::CliResult r = runJointkin(test::sourcePath("examples/static_trial.mat"),
                                          test::sourcePath("examples/jump_dynamic.mat"), out);
    EXPECT_EQ(r.exitCode, kExitOk) << r.err;
    EXPECT_TRUE(contains(r.out, "247 frames"));
    EXPECT_TRUE(contains(r.out, out));
    EXPECT_TRUE(fs::is_regular_file(out));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{out});  // no partial left
}

TEST(CliRun, AMissingOutputFolderIsMadeAnUnmakeableOneNamed) {
    const std::string dir = test::makeTestDir();
    const std::string folder = dir + "/results/today";
    test::CliResult r =
        runJointkin(test::sourcePath("examples/static_trial.mat"),
                    test::sourcePath("examples/jump_dynamic.mat"), folder + "/out.h5");
    EXPECT_EQ(r.exitCode, kExitOk) << r.err;
    EXPECT_TRUE(fs::is_regular_file(folder + "/out.h5"));
    // A folder that cannot be made (a file stands where it would go).
    test::writeTextFile(dir + "/file", "x");
    r = runJointkin(test::sourcePath("examples/static_trial.mat"),
                    test::sourcePath("examples/jump_dynamic.mat"), dir + "/file/sub/out.h5");
    EXPECT_EQ(r.exitCode, kExitFailed);
    EXPECT_TRUE(contains(r.err, dir + "/file/sub")) << r.err;
    EXPECT_TRUE(contains(r.err, "cannot create the output folder")) << r.err;
}

TEST(CliRun, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
    const std::string dir = test::makeTestDir();
    fs::create_directories(dir + "/sub");
    const std::string staticPath = dir + "/static.mat", trial = dir + "/jump.mat";
    fs::copy_file(test::sourcePath("examples/static_trial.mat"), staticPath);
    fs::copy_file(test::sourcePath("examples/jump_dynamic.mat"), trial);
    const std::string model = dir + "/knee.xml";
    fs::copy_file(getModelPath(), model);
    fs::create_symlink(model, dir + "/link.h5");
    const std::string before[] = {test::readTextFile(staticPath), test::readTextFile(trial),
                                  test::readTextFile(model)};
    // The static trial itself, the trial spelled another way, the model by a symlink.
    for (const std::string& out : {staticPath, dir + "/sub/../jump.mat", dir + "/link.h5"}) {
        const test::CliResult r = test::runCli({"run", "--model", model, "--static", staticPath,
                                                "--trial", trial, "--out", out, "--quiet"});
        EXPECT_EQ(r.exitCode, kExitFailed) << out;
        EXPECT_TRUE(contains(r.err, "the output is the same file as the")) << r.err;
        EXPECT_TRUE(contains(r.err, out)) << r.err;
    }
    EXPECT_EQ(test::readTextFile(staticPath), before[0]);
    EXPECT_EQ(test::readTextFile(trial), before[1]);
    EXPECT_EQ(test::readTextFile(model), before[2]);
    EXPECT_TRUE(fs::is_symlink(dir + "/link.h5"));
}

TEST(CliRun, OutOverridesTheSetupsOutput) {
    const std::string dir = test::makeTestDir();
    const std::string out = dir + "/elsewhere.h5";
    const test::CliResult r = test::runCli(
        {"run", test::sourcePath("config/example_setup.xml"), "--out", out, "--quiet"});
    EXPECT_EQ(r.exitCode, kExitOk) << r.err;
    EXPECT_TRUE(fs::is_regular_file(out));
}

TEST(CliRun, TrialMissingAMarkerFailsAndWritesNothing) {
    const std::string dir = test::makeTestDir();
    const std::vector<std::string> markers = {"T1", "T2", "T3", "S1", "S2"};  // no S3
    const std::string trial = writeTrc(dir + "/no_s3.trc", markers, "mm", makeDynamicRows(markers));
    const test::CliResult r = runJointkin(writeStaticTrc(dir), trial, dir + "/out.h5");
    EXPECT_EQ(r.exitCode, kExitFailed);
    EXPECT_TRUE(contains(r.err, trial));
    EXPECT_TRUE(contains(r.err, "'S3'"));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});
}

TEST(CliRun, ModelNamingAnAbsentMarkerFailsAndWritesNothing) {
    const std::string dir = test::makeTestDir();
    const std::string model = dir + "/knee_s9.xml";
    std::string text = test::readTextFile(getModelPath());
    const size_t at = text.find("plane=\"S3\"");
    ASSERT_NE(at, std::string::npos);
    test::writeTextFile(model, text.replace(at, 10, "plane=\"S9\""));
    const std::string staticPath = test::sourcePath("examples/static_trial.mat");
    const test::CliResult r =
        test::runCli({"run", "--model", model, "--static", staticPath, "--trial",
                      test::sourcePath("examples/jump_dynamic.mat"), "--out", dir + "/out.h5"});
    EXPECT_EQ(r.exitCode, kExitFailed);
    EXPECT_TRUE(contains(r.err, staticPath));  // the static trial is checked first
    EXPECT_TRUE(contains(r.err, "'S9'"));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});
}

TEST(CliRun, AModelNamingAC3dAngleIsToldItIsAnAngleNotAMarker) {
    const std::string dir = test::makeTestDir();
    const std::string model = dir + "/knee_angles.xml";
    test::writeTextFile(model, test::replaceFirst(test::readTextFile(getModelPath()), "to=\"ASIS\"",
                                                  "to=\"LKneeAngles\""));
    const std::string vicon = test::dataPath("vicon/FunctionalStatic.c3d");
    const test::CliResult r = test::runCli(
        {"run", "--model", model, "--static", vicon, "--trial", vicon, "--out", dir + "/out.h5"});
    EXPECT_EQ(r.exitCode, kExitFailed);
    EXPECT_TRUE(
        contains(r.err, "marker 'LKneeAngles' used by anatomical frame of segment 'thigh'"));
    EXPECT_TRUE(
        contains(r.err, "the file holds it as a POINT:ANGLES point, not a marker position"));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});
}

// A three-frame static trial in which the model's T1 and an extra HEAD
// marker, which the model never reads, move by 8 and 20 mm in frame 2.
std::string writeMovingStaticTrc(const std::string& dir) {
    std::vector<std::string> names;
    TrcRows rows(3);
    for (int f = 0; f < 3; ++f) {
        for (const NamedPoint& p : kStaticMarkers_mm) {
            const double shift = f == 2 && std::string(p.name) == "T1" ? 8 : 0;
            rows[f].insert(rows[f].end(), {p.x_mm + shift, p.y_mm, p.z_mm});
        }
        rows[f].insert(rows[f].end(), {0.0, 0.0, 1700.0 + (f == 2 ? 20 : 0)});
    }
    for (const NamedPoint& p : kStaticMarkers_mm) names.push_back(p.name);
    names.push_back("HEAD");
    return writeTrc(dir + "/static_moving.trc", names, "mm", rows);
}

TEST(CliOutput, TheStaticSpreadWarningNamesOnlyMarkersTheModelUses) {
    const std::string dir = test::makeTestDir();
    const std::string trial =
        writeTrc(dir + "/dynamic.trc", kClusterMarkers, "mm", makeDynamicRows(kClusterMarkers));
    const test::CliResult r = runJointkin(writeMovingStaticTrc(dir), trial, dir + "/out.h5");
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;
    // Frame 2 is 8 mm off, the mean 8/3 mm: 16/3 = 5.33 mm from it.
    EXPECT_TRUE(
        contains(r.err, "warning: " + dir + "/static_moving.trc: marker 'T1' moves up to 5.33 mm"));
    EXPECT_FALSE(contains(r.err, "HEAD"));
}

TEST(CliOutput, QuietKeepsStderrToErrors) {
    const std::string dir = test::makeTestDir();
    const std::string staticPath = writeMovingStaticTrc(dir);
    const std::string trial =
        writeTrc(dir + "/dynamic.trc", kClusterMarkers, "mm", makeDynamicRows(kClusterMarkers));
    const test::CliResult quiet = runJointkin(staticPath, trial, dir + "/out.h5", {"--quiet"});
    EXPECT_EQ(quiet.exitCode, kExitOk) << quiet.err;
    EXPECT_EQ(quiet.err, "");  // the warning about T1 is not printed
    EXPECT_EQ(quiet.out, "");
    EXPECT_TRUE(fs::is_regular_file(dir + "/out.h5"));

    const std::vector<std::string> noS3 = {"T1", "T2", "T3", "S1", "S2"};
    const std::string bad = writeTrc(dir + "/no_s3.trc", noS3, "mm", makeDynamicRows(noS3));
    const test::CliResult failed = runJointkin(staticPath, bad, dir + "/bad.h5", {"--quiet"});
    EXPECT_EQ(failed.exitCode, kExitFailed);
    EXPECT_TRUE(contains(failed.err, "'S3'"));  // errors still reach stderr
    EXPECT_FALSE(contains(failed.err, "warning"));
}

TEST(CliRun, BlankSamplesInvalidateExactlyTheirFrames) {
    // T1 blank in Frame# 3 and 4 (0-based frames 2 and 3).
    const std::string dir = test::makeTestDir();
    TrcRows rows = makeDynamicRows(kClusterMarkers);
    for (int f : {2, 3})
        for (int c = 0; c < 3; ++c) rows[f][findColumn(kClusterMarkers, "T1", c)] = kNaN;
    const std::string trial = writeTrc(dir + "/gaps.trc", kClusterMarkers, "mm", rows);
    const std::string out = dir + "/out.h5";
    const test::CliResult r = runJointkin(writeStaticTrc(dir), trial, out);
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;
    EXPECT_TRUE(contains(r.out, "6 of 8 frames valid"));
    const FrameDatasets d = readFrameDatasets(dir, out, "gaps");
    EXPECT_EQ(d.valid, (std::vector<int>{1, 1, 0, 0, 1, 1, 1, 1}));
    EXPECT_EQ(d.thighFlags, (std::vector<int>{0, 0, 1, 1, 0, 0, 0, 0}));  // marker missing
    EXPECT_EQ(d.shankFlags, (std::vector<int>(kDynamicFrames, 0)));
    EXPECT_EQ(d.kneeFlags, (std::vector<int>{0, 0, 1, 1, 0, 0, 0, 0}));  // proximal not built
}

TEST(CliRun, CollinearClusterInvalidatesItsFrame) {
    // Frame# 5 (0-based frame 4): T3 halfway between T1 and T2.
    const std::string dir = test::makeTestDir();
    TrcRows rows = makeDynamicRows(kClusterMarkers);
    const int f = 4;
    for (int c = 0; c < 3; ++c)
        rows[f][findColumn(kClusterMarkers, "T3", c)] =
            (rows[f][findColumn(kClusterMarkers, "T1", c)] +
             rows[f][findColumn(kClusterMarkers, "T2", c)]) /
            2;
    const std::string trial = writeTrc(dir + "/line.trc", kClusterMarkers, "mm", rows);
    const std::string out = dir + "/out.h5";
    const test::CliResult r = runJointkin(writeStaticTrc(dir), trial, out);
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;
    const FrameDatasets d = readFrameDatasets(dir, out, "line");
    EXPECT_EQ(d.valid, (std::vector<int>{1, 1, 1, 1, 0, 1, 1, 1}));
    EXPECT_EQ(d.thighFlags, (std::vector<int>{0, 0, 0, 0, 2, 0, 0, 0}));  // degenerate
    EXPECT_EQ(d.kneeFlags, (std::vector<int>{0, 0, 0, 0, 1, 0, 0, 0}));
}

TEST(CliRun, AnglesFollowTheConstructedFlexionInDegreesAndRadians) {
    const std::string dir = test::makeTestDir();
    const std::string staticPath = writeStaticTrc(dir);
    const std::string trial =
        writeTrc(dir + "/flex.trc", kClusterMarkers, "mm", makeDynamicRows(kClusterMarkers));
    const std::string deg = dir + "/deg.h5", rad = dir + "/rad.h5";
    ASSERT_EQ(runJointkin(staticPath, trial, deg).exitCode, kExitOk);
    const test::CliResult r = runJointkin(staticPath, trial, rad, {"--angle-units", "rad"});
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;

    const AngleDataset a = readAngleDataset(dir, deg, "flex", "grood_suntay");
    EXPECT_EQ(a.units, "deg");
    ASSERT_EQ(a.values.size(), 3u * kDynamicFrames);
    for (int f = 1; f < kDynamicFrames; ++f) {
        EXPECT_NEAR(a.values[3 * f] - a.values[0], kFlexionPerFrame_deg * f, kTrcRounding_deg) << f;
        EXPECT_NEAR(a.values[3 * f + 1], a.values[1], kTrcRounding_deg) << f;
        EXPECT_NEAR(a.values[3 * f + 2], a.values[2], kTrcRounding_deg) << f;
    }
    const AngleDataset b = readAngleDataset(dir, rad, "flex", "grood_suntay");
    EXPECT_EQ(b.units, "rad");
    ASSERT_EQ(b.values.size(), a.values.size());
    for (size_t i = 0; i < a.values.size(); ++i)
        EXPECT_NEAR(b.values[i] * kDegPerRad, a.values[i], test::tol::kRoundoff) << i;
}

TEST(CliRun, UnknownUnitInTrcHeaderFails) {
    const std::string dir = test::makeTestDir();
    const std::string trial = writeTrc(dir + "/furlong.trc", kClusterMarkers, "furlong",
                                       makeDynamicRows(kClusterMarkers));
    const test::CliResult r = runJointkin(writeStaticTrc(dir), trial, dir + "/out.h5");
    EXPECT_EQ(r.exitCode, kExitFailed);
    EXPECT_TRUE(contains(r.err, trial));
    EXPECT_TRUE(contains(r.err, "furlong"));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});
}

// The case: a dynamic trial in mm whose header says m. Its static
// trial is right, so only the comparison of the clusters can catch it.
TEST(CliRun, ADynamicTrialInMillimetresLabelledMetresFailsNamingTheTrial) {
    const std::string dir = test::makeTestDir();
    const std::string trial =
        writeTrc(dir + "/mm_as_m.trc", kClusterMarkers, "m", makeDynamicRows(kClusterMarkers));
    const test::CliResult r = runJointkin(writeStaticTrc(dir), trial, dir + "/out.h5");
    EXPECT_EQ(r.exitCode, kExitFailed);
    EXPECT_TRUE(contains(r.err, trial + ": segment 'thigh': T2 to T1 is 99.4 m"));
    EXPECT_TRUE(contains(r.err, "0.0994 m in the static trial"));  // the document's T1-T2
    EXPECT_TRUE(contains(r.err, "looks like mm read as m (the trial's unit was declared by"));
    EXPECT_TRUE(contains(r.err, "segment 'shank'"));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});
    // The same rows in cm under "cm" are right.
    const std::string cm =
        writeTrc(dir + "/cm.trc", kClusterMarkers, "cm", makeDynamicRows(kClusterMarkers, 0.1));
    EXPECT_EQ(runJointkin(writeStaticTrc(dir), cm, dir + "/cm.h5").exitCode, 0);
}

TEST(CliRun, UnitsOptionConflictingWithTheFileFails) {
    // The static trial is in metres and the dynamic one in mm; each file says
    // so, and --units m contradicts the dynamic one.
    const std::string dir = test::makeTestDir();
    const std::string staticPath = writeStaticTrc(dir, "m");
    const std::string trial =
        writeTrc(dir + "/walk.trc", kClusterMarkers, "mm", makeDynamicRows(kClusterMarkers));
    const test::CliResult r = runJointkin(staticPath, trial, dir + "/out.h5", {"--units", "m"});
    EXPECT_EQ(r.exitCode, kExitFailed);
    EXPECT_TRUE(contains(r.err, trial));
    EXPECT_TRUE(contains(r.err, "mm"));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});

    // Without the option both files are read in their own units.
    const test::CliResult ok = runJointkin(staticPath, trial, dir + "/out.h5");
    EXPECT_EQ(ok.exitCode, kExitOk) << ok.err;
    EXPECT_TRUE(contains(ok.out, "8 of 8 frames valid"));
}

TEST(CliRun, FailureAfterTheOutputIsOpenedLeavesNoFile) {
    // Two trials with the same file stem collide in the HDF5 file: the error is
    // found while writing, after the temporary file exists.
    const std::string dir = test::makeTestDir();
    fs::create_directories(dir + "/a");
    fs::create_directories(dir + "/b");
    const TrcRows rows = makeDynamicRows(kClusterMarkers);
    const std::string first = writeTrc(dir + "/a/walk.trc", kClusterMarkers, "mm", rows);
    const std::string second = writeTrc(dir + "/b/walk.trc", kClusterMarkers, "mm", rows);
    const test::CliResult r =
        runJointkin(writeStaticTrc(dir), first, dir + "/out.h5", {"--trial", second});
    EXPECT_EQ(r.exitCode, kExitFailed);
    EXPECT_TRUE(contains(r.err, "walk"));
    EXPECT_EQ(findOutputFiles(dir), std::vector<std::string>{});
}

}  // namespace
}  // namespace jointkin
