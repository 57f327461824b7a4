// Shared test helpers: temporary folders, paths, rotation matchers, named
// tolerances, random rotations and running the command-line tool.
#pragma once

#include <SimTKcommon.h>
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "jointkin/marker_trial.h"

namespace jointkin::test {

/// Named tolerances, each with its reason.
namespace tol {
/// Noise-free synthetic data: only floating-point rounding separates the
/// recovered angles from the generating ones (the issue asks for <= 1e-9 deg).
constexpr double kExactAngle_deg = 1e-9;
constexpr double kExactAngle_rad = kExactAngle_deg * 3.14159265358979323846 / 180;
/// Two double computations of the same closed form differ by a few ulps.
constexpr double kRoundoff = 1e-12;
}  // namespace tol

/// A missing sample or an undefined angle, as the library writes it.
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// SHA-256 of "abc" and of no bytes (FIPS 180-4 examples), for stand-in files
/// whose digest is known without the code under test.
constexpr const char* kSha256Abc =
    "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
constexpr const char* kSha256Empty =
    "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
/// XXH3-128 of the same, as `xxhsum -H2` (xxHash's own tool) prints them.
constexpr const char* kXxh3Abc = "06b05ab6733a618578af5f94892f3950";
constexpr const char* kXxh3Empty = "99aa06d3014798d86001c324468d497f";

/// A fresh, empty folder for this test only:
/// $JOINTKIN_TEST_TMP/<suite>.<test>[/<name>]. Created, emptied if it exists.
std::string makeTestDir(const std::string& name = "");
/// Path inside the source tree.
std::string sourcePath(const std::string& relative);
/// Path of a sample file in tests/data/ (see the SOURCE.md beside it). A
/// missing file fails the calling test with its name; the path is returned
/// either way, so the test's own reads then fail cleanly.
std::string dataPath(const std::string& relative);
std::string readTextFile(const std::string& path);
void writeTextFile(const std::string& path, const std::string& text);
/// `text` with its first occurrence of `from` replaced by `to`; fails the test
/// if `from` does not occur.
std::string replaceFirst(std::string text, const std::string& from, const std::string& to);

/// Angle (radians) of the rotation ~a * b: 0 when the rotations are equal.
double calcAngleBetween(const SimTK::Rotation& a, const SimTK::Rotation& b);
::testing::AssertionResult rotationsNear(const SimTK::Rotation& a, const SimTK::Rotation& b,
                                         double tol_rad);

/// Uniformly distributed random rotation (via a normalised Gaussian quaternion).
SimTK::Rotation makeRandomRotation(std::mt19937_64& rng);

/// The source document's static trial (SPEC.md): marker name and mm, lab Z up.
struct NamedPoint {
    const char* name;
    double x_mm, y_mm, z_mm;
};
extern const NamedPoint kStaticMarkers_mm[12];

/// Label -> missing samples, from the marker table `jointkin inspect` prints.
std::map<std::string, long> parseMarkerTable(const std::string& inspectOutput);

/// A trial from columns of x, y, z (metres) per marker; times f / 100,
/// unitSource "file".
MarkerTrial makeMarkerTrial(const std::vector<std::string>& labels,
                            const std::vector<Eigen::Matrix3Xd>& positions_m,
                            const std::string& sourceFile = "hand.csv");
/// A trial file of the source tree read with default options.
MarkerTrial readExampleTrial(const std::string& relative);
/// Bit-for-bit equality of two trials' labels, times and coordinates (NaN
/// equals NaN).
void expectSameTrial(const MarkerTrial& a, const MarkerTrial& b);

/// Runs `call` and expects it to throw jointkin::Error whose message contains
/// every string of `parts`; any other outcome fails the test.
void expectError(const std::function<void()>& call, const std::vector<std::string>& parts);
/// expectError for a `call` that reads the FIFO `fifo` (made here): it must
/// throw within 10 s. If it blocks instead, the test fails and the call is
/// released by opening the FIFO for writing (so the test ends).
void expectErrorWithoutBlocking(const std::string& fifo, const std::function<void()>& call,
                                const std::vector<std::string>& parts);

/// Runs the jointkin command-line tool with `args` (no shell), capturing output.
struct CliResult {
    int exitCode = -1;
    std::string out, err;
};
CliResult runCli(const std::vector<std::string>& args);

}  // namespace jointkin::test
