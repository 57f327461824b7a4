#include "support/test_support.h"

#include "jointkin/error.h"
#include "jointkin/trial_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>

namespace fs = std::filesystem;

namespace jointkin::test {

std::string makeTestDir(const std::string& name) {
    const char* root = std::getenv("JOINTKIN_TEST_TMP");
    fs::path dir = root ? fs::path(root) : fs::temp_directory_path() / "jointkin_tests";
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string leaf = info ? std::string(info->test_suite_name()) + "." + info->name() : "no_test";
    for (char& c : leaf)
        if (c == '/') c = '_';
    dir /= leaf;
    if (!name.empty()) dir /= name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

std::string sourcePath(const std::string& relative) {
    return (fs::path(JOINTKIN_SOURCE_DIR) / relative).string();
}

std::string dataPath(const std::string& relative) {
    const fs::path path = fs::path(JOINTKIN_SOURCE_DIR) / "tests" / "data" / relative;
    if (!fs::is_regular_file(path))
        ADD_FAILURE() << "missing test data file " << path.string()
                      << " (the sample files ship in tests/data/, see its SOURCE.md files)";
    return path.string();
}

std::string readTextFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) ADD_FAILURE() << "cannot read " << path;
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

void writeTextFile(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) ADD_FAILURE() << "cannot write " << path;
}

std::string replaceFirst(std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    if (at == std::string::npos) {
        ADD_FAILURE() << "'" << from << "' does not occur in the document";
        return text;
    }
    return text.replace(at, from.size(), to);
}

double calcAngleBetween(const SimTK::Rotation& a, const SimTK::Rotation& b) {
    const SimTK::Rotation R = ~a * b;
    const double cosAngle = (R[0][0] + R[1][1] + R[2][2] - 1) / 2;
    // acos loses precision near 0; use the sine from the skew part as well.
    const double s =
        0.5 * std::sqrt(SimTK::square(R[2][1] - R[1][2]) + SimTK::square(R[0][2] - R[2][0]) +
                        SimTK::square(R[1][0] - R[0][1]));
    return std::atan2(s, cosAngle);
}

::testing::AssertionResult rotationsNear(const SimTK::Rotation& a, const SimTK::Rotation& b,
                                         double tol_rad) {
    const double angle = calcAngleBetween(a, b);
    if (angle <= tol_rad) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "rotations differ by " << angle << " rad (tolerance " << tol_rad << ")\n"
           << a << "\nvs\n"
           << b;
}

SimTK::Rotation makeRandomRotation(std::mt19937_64& rng) {
    std::normal_distribution<double> normal;
    SimTK::Vec4 q(normal(rng), normal(rng), normal(rng), normal(rng));
    q /= q.norm();
    return SimTK::Rotation(SimTK::Quaternion(q));
}

const NamedPoint kStaticMarkers_mm[12] = {
    {"ASIS", 325.0862, 522.0791, 1027.1},       {"PSIS", 337.5655, 695.8406, 1052.7},
    {"LAT_KNEE", 293.3926, 495.8734, 499.9116}, {"MED_KNEE", 406.9175, 495.8000, 486.6986},
    {"LAT_ANKLE", 315.9144, 544.0333, 78.1969}, {"MED_ANKLE", 402.7979, 526.1310, 103.6250},
    {"T1", 263.9885, 520.7175, 708.1314},       {"T2", 328.6312, 452.4911, 675.8262},
    {"T3", 292.6235, 470.0835, 622.2356},       {"S1", 270.4434, 522.7805, 322.9194},
    {"S2", 331.8686, 472.3892, 283.1944},       {"S3", 300.1669, 508.5782, 219.0040},
};

std::map<std::string, long> parseMarkerTable(const std::string& inspectOutput) {
    std::map<std::string, long> table;
    std::istringstream lines(inspectOutput);
    std::string line;
    bool inTable = false;
    while (std::getline(lines, line)) {
        std::istringstream words(line);
        std::string label;
        long missing = -1;
        words >> label;
        if (label == "marker") {
            inTable = true;
            continue;
        }
        if (inTable && line.empty()) break;  // a C3D file's other points and channels follow
        if (inTable && line.rfind("  ", 0) == 0 && (words >> missing)) table[label] = missing;
    }
    return table;
}

void expectError(const std::function<void()>& call, const std::vector<std::string>& parts) {
    try {
        call();
        ADD_FAILURE() << "expected jointkin::Error";
    } catch (const Error& e) {
        const std::string message = e.what();
        for (const std::string& part : parts)
            EXPECT_NE(message.find(part), std::string::npos)
                << "message '" << message << "' lacks '" << part << "'";
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected jointkin::Error, got " << e.what();
    }
}

void expectErrorWithoutBlocking(const std::string& fifo, const std::function<void()>& call,
                                const std::vector<std::string>& parts) {
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0) << fifo;
    std::future<void> done = std::async(std::launch::async, [&] { expectError(call, parts); });
    if (done.wait_for(std::chrono::seconds(10)) == std::future_status::ready) return;
    ADD_FAILURE() << "reading the FIFO " << fifo << " blocked";
    const int writer = ::open(fifo.c_str(), O_WRONLY);  // the reader sees an empty file
    if (writer >= 0) ::close(writer);
    done.wait();
}

CliResult runCli(const std::vector<std::string>& args) {
    const std::string dir = makeTestDir("cli_capture");
    const std::string outPath = dir + "/stdout.txt", errPath = dir + "/stderr.txt";
    CliResult result;
    const pid_t pid = fork();
    if (pid == 0) {
        FILE* o = std::freopen(outPath.c_str(), "w", stdout);
        FILE* e = std::freopen(errPath.c_str(), "w", stderr);
        (void)o;
        (void)e;
        std::vector<char*> argv;
        std::string exe = JOINTKIN_CLI_PATH;
        argv.push_back(exe.data());
        std::vector<std::string> copy = args;
        for (std::string& a : copy) argv.push_back(a.data());
        argv.push_back(nullptr);
        execv(exe.c_str(), argv.data());
        _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    result.out = readTextFile(outPath);
    result.err = readTextFile(errPath);
    return result;
}

MarkerTrial makeMarkerTrial(const std::vector<std::string>& labels,
                            const std::vector<Eigen::Matrix3Xd>& positions_m,
                            const std::string& sourceFile) {
    MarkerTrial trial;
    trial.sourceFile = sourceFile;
    trial.unitSource = "file";
    const long n = positions_m.empty() ? 0 : positions_m.front().cols();
    for (long f = 0; f < n; ++f) trial.time_s.push_back(static_cast<double>(f) / 100);
    for (size_t m = 0; m < labels.size(); ++m) trial.addMarker(labels[m], positions_m[m]);
    return trial;
}

MarkerTrial readExampleTrial(const std::string& relative) {
    return readTrial(sourcePath(relative), TrialReadOptions{});
}

void expectSameTrial(const MarkerTrial& a, const MarkerTrial& b) {
    ASSERT_EQ(a.labels, b.labels);
    ASSERT_EQ(a.time_s, b.time_s);
    for (int m = 0; m < a.markerCount(); ++m) {
        ASSERT_EQ(a.positions[m].cols(), b.positions[m].cols());
        for (Eigen::Index f = 0; f < a.positions[m].cols(); ++f)
            for (Eigen::Index c = 0; c < 3; ++c) {
                const double x = a.positions[m](c, f), y = b.positions[m](c, f);
                if (std::isnan(x) && std::isnan(y)) continue;
                ASSERT_EQ(x, y) << a.labels[m] << " frame " << f << " coordinate " << c;
            }
    }
}

}  // namespace jointkin::test
