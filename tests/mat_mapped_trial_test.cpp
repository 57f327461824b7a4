// MappedMatTrial (a .mat v5 trial read in place) against importTrial(), which
// reads the same file into memory with matio: the same doubles for every
// sample, and the kernel's results equal to the bit, on a trial with NaN
// gaps, millimetres, a lab-axes rotation and a marker map, in several blocks.
#include <gtest/gtest.h>
#include <matio.h>
#include <sched.h>
#include <stdlib.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "jointkin/checksum.h"
#include "jointkin/kinematics_block.h"
#include "jointkin/mat_mapped_trial.h"
#include "jointkin/model_xml.h"
#include "jointkin/run.h"
#include "jointkin/static_checks.h"
#include "jointkin/trial_io.h"
#include "run/subject_pipeline.h"
#include "support/h5_reader.h"
#include "support/test_support.h"

namespace {

using namespace jointkin;
using test::kNaN;

constexpr long kRepeats = 20;  // 20 x the 247-frame jump: 4940 frames, several blocks

::testing::AssertionResult isSameBits(double a, double b) {
    std::uint64_t x, y;
    std::memcpy(&x, &a, 8);
    std::memcpy(&y, &b, 8);
    if (x == y) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << a << " != " << b;
}

// Model names -> the names the file uses (the marker map undoes it).
std::string fileLabel(const std::string& label) {
    return "file_" + label;
}

struct MappedFixture {
    std::string path;
    ImportSpec spec;
};

// A v5 file written by matio (an independent writer): double variables,
// then a `units` of "mm" when it is closed.
class MatWriter {
  public:
    MatWriter(const std::string& path, matio_compression compression, std::string units = "mm")
        : mat_(Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5)),
          compression_(compression),
          units_(std::move(units)) {
        EXPECT_NE(mat_, nullptr) << path;
    }
    ~MatWriter() {
        size_t dims[2] = {1, units_.size()};
        matvar_t* v = Mat_VarCreate("units", MAT_C_CHAR, MAT_T_UINT8, 2, dims, units_.data(), 0);
        EXPECT_EQ(Mat_VarWrite(mat_, v, compression_), 0);
        Mat_VarFree(v);
        Mat_Close(mat_);
    }
    MatWriter(const MatWriter&) = delete;
    MatWriter& operator=(const MatWriter&) = delete;

    void write(const std::string& name, Eigen::MatrixXd value) {
        size_t dims[2] = {static_cast<size_t>(value.rows()), static_cast<size_t>(value.cols())};
        matvar_t* v =
            Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, value.data(), 0);
        EXPECT_EQ(Mat_VarWrite(mat_, v, compression_), 0) << name;
        Mat_VarFree(v);
    }

  private:
    mat_t* mat_;
    matio_compression compression_;
    std::string units_;
};

Eigen::Matrix3d toEigen(const SimTK::Rotation& R) {
    Eigen::Matrix3d m;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m(i, j) = R[i][j];
    return m;
}

// The bundled jump repeated, written by matio as an uncompressed v5 file in
// mm with y-up lab axes (file = R^T model, exact for a signed permutation),
// file labels, one unmapped extra marker, and NaN gaps in one coordinate at
// tile (1024) and block (1500) edges and a whole-marker gap.
MappedFixture writeFixture(const std::string& dir, matio_compression compression,
                           const std::string& name, long repeats = kRepeats,
                           const std::string& units = "mm") {
    if (repeats * 247 <= 3100)
        throw std::invalid_argument("writeFixture: its gaps need 3,101 frames");
    MappedFixture fx;
    fx.path = dir + "/" + name;
    fx.spec.R_LabFile = *parseLabAxes("y-up");
    const MarkerTrial jump = readMatTrial(test::sourcePath("examples/jump_dynamic.mat"), {});
    for (const std::string& label : jump.labels)
        fx.spec.markerMap.emplace_back(fileLabel(label), label);
    const long n0 = jump.frameCount(), n = n0 * repeats;
    const Eigen::Matrix3d R = toEigen(fx.spec.R_LabFile);
    MatWriter mat(fx.path, compression, units);
    Eigen::MatrixXd time(n, 1);
    for (long f = 0; f < n; ++f) time(f, 0) = 0.01 * static_cast<double>(f);
    mat.write("time", time);
    for (int m = 0; m <= jump.markerCount(); ++m) {
        Eigen::MatrixXd p(n, 3);
        for (long f = 0; f < n; ++f) {
            const Eigen::Vector3d model =
                m < jump.markerCount() ? Eigen::Vector3d(jump.positions[m].col(f % n0))
                                       : Eigen::Vector3d(0.1 * static_cast<double>(f), -0.25, 1.5);
            p.row(f) = 1000.0 * (R.transpose() * model).transpose();
        }
        for (long f : {0L, 1023L, 1024L, 1499L, 1500L, 2047L, n - 1}) p(f, (f + m) % 3) = kNaN;
        if (m == 1)
            for (long f = 3000; f < 3100; ++f) p.row(f).setConstant(kNaN);
        mat.write(m < jump.markerCount() ? fileLabel(jump.labels[m]) : "EXTRA", p);
    }
    return fx;
}

// Expects every sample of `b` to be the bits of `a`'s, read in tiles of
// uneven size; returns the samples NaN in all three coordinates.
long expectSameSamples(const MarkerTrial& a, const MarkerColumnsSource& b) {
    const long n = a.frameCount();
    std::vector<double> x(n), y(n), z(n);
    long nanSamples = 0;
    for (int m = 0; m < a.markerCount(); ++m)
        for (long begin = 0; begin < n; begin += 1000) {
            const long count = std::min(1000L + m, n - begin);
            b.fillColumns(m, begin, count, x.data(), y.data(), z.data());
            for (long f = 0; f < count; ++f) {
                const double* p = a.positions[m].data() + 3 * (begin + f);
                EXPECT_TRUE(isSameBits(x[f], p[0]) && isSameBits(y[f], p[1]) &&
                            isSameBits(z[f], p[2]))
                    << a.labels[m] << " frame " << begin + f;
                nanSamples += std::isnan(x[f]) && std::isnan(y[f]) && std::isnan(z[f]);
            }
        }
    return nanSamples;
}

TEST(MappedMatTrial, EverySampleEqualsTheImportedTrialBitForBit) {
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "mapped.mat");
    const ImportedTrial imported = importTrial(fx.path, fx.spec, nullptr);
    const std::unique_ptr<MappedMatTrial> mapped = MappedMatTrial::open(fx.path, fx.spec);
    ASSERT_NE(mapped, nullptr);
    const MarkerTrial& a = imported.trial;
    const MarkerTrial& b = mapped->getTrial();
    ASSERT_EQ(a.labels, b.labels);  // the marker map applied, "EXTRA" kept
    EXPECT_NE(b.findMarker("T1"), -1);
    EXPECT_NE(b.findMarker("EXTRA"), -1);
    EXPECT_EQ(a.time_s, b.time_s);
    EXPECT_FALSE(a.time_s.isInPlace());
    // A small file is read into a pooled buffer, which goes back to the pool
    // after its trial: its times are its own (a mapped file's are read in
    // place: ALargeFilesMarkersAndDigestAreReadNotMapped).
    EXPECT_FALSE(b.time_s.isInPlace());
    EXPECT_EQ(a.fileUnit, LengthUnit::Millimetre);
    EXPECT_EQ(a.fileUnit, b.fileUnit);
    EXPECT_EQ(a.unitSource, b.unitSource);
    EXPECT_TRUE(isSameBits(a.findSampleRate(), b.findSampleRate()));
    EXPECT_TRUE(b.positions.empty());                                     // the file holds them
    EXPECT_GE(expectSameSamples(a, *mapped), 7 * a.markerCount() + 100);  // gaps whole
    // Without a lab rotation (which spreads a NaN coordinate over all three
    // anyway) the NaN rule alone must make each gap whole.
    ImportSpec zUp = fx.spec;
    zUp.R_LabFile = SimTK::Rotation();
    const ImportedTrial unrotated = importTrial(fx.path, zUp, nullptr);
    EXPECT_GE(expectSameSamples(unrotated.trial, *MappedMatTrial::open(fx.path, zUp)),
              7 * a.markerCount() + 100);
    const long n = a.frameCount();
    std::vector<double> x(n), y(n), z(n);
    // A sample against the written value: mm to m, then y-up to z-up.
    const int t1 = b.findMarker("T1");
    mapped->fillColumns(t1, 5, 1, x.data(), y.data(), z.data());
    const MarkerTrial jump = readMatTrial(test::sourcePath("examples/jump_dynamic.mat"), {});
    const Eigen::Vector3d truth = jump.positions[jump.findMarker("T1")].col(5);
    EXPECT_NEAR(x[0], truth[0], 1e-12);
    EXPECT_NEAR(y[0], truth[1], 1e-12);
    EXPECT_NEAR(z[0], truth[2], 1e-12);
}

// Every output of the stream, as doubles (poses as 12 numbers per frame).
std::vector<double> streamAll(const Model& model, const Calibration& calibration,
                              const MarkerColumnsSource& markers, bool storePoses) {
    std::vector<double> out;
    StreamOptions options{1500, 2};
    options.storePoses = storePoses;
    streamTrialKinematics(model, calibration, markers, options, [&](const KinematicsBlock& b) {
        for (const KinematicsBlock::Segment& s : b.segments) {
            EXPECT_EQ(s.X_GcsAcs.size(), storePoses ? static_cast<size_t>(b.count) : 0u);
            for (const SimTK::Transform& X : s.X_GcsAcs)
                for (int i = 0; i < 3; ++i) {
                    for (int j = 0; j < 3; ++j) out.push_back(X.R()[i][j]);
                    out.push_back(X.p()[i]);
                }
            for (long f = 0; f < b.count; ++f) out.push_back(s.flags[f]);
            out.insert(out.end(), s.fitResidual_m.begin(), s.fitResidual_m.end());
        }
        for (const KinematicsBlock::Joint& j : b.joints) {
            for (long f = 0; f < b.count; ++f) out.push_back(j.flags[f]);
            for (const auto& set : j.sets) out.insert(out.end(), set.begin(), set.end());
        }
        for (const auto& p : b.landmarks) out.insert(out.end(), p.begin(), p.end());
    });
    return out;
}

// Mappings of this process advised as huge pages (VmFlags "hg"): the block
// workers' array chunks (jointkin/array_memory.h).
int countHugePageMappings() {
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    int count = 0;
    while (std::getline(smaps, line))
        if (line.rfind("VmFlags:", 0) == 0 && (line + " ").find(" hg ") != std::string::npos)
            ++count;
    return count;
}

TEST(MappedMatTrial, BlockWorkersGiveBackTheirMemoryWhenTheyEnd) {
    // Every trial of two threads starts a block worker, whose blocks and
    // staged reads live in its chunks; they must go when the worker ends. A
    // worker that reached its caller's thread_local blocks unconstructed
    // never freed them: a chunk more for every trial.
    std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string mode;
    std::getline(thp, mode);
    const char* advice = std::getenv("JOINTKIN_HUGE_PAGES");
    if (mode.empty() || mode.find("[never]") != std::string::npos ||
        (advice && std::string(advice) == "0"))
        GTEST_SKIP() << "no huge pages asked for here, nothing to count";
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "workers.mat");
    const Model model = readModelFile(test::sourcePath("models/knee_right.xml"));
    const MarkerTrial still = readMatTrial(test::sourcePath("examples/static_trial.mat"), {});
    const Calibration calibration = calcCalibration(model, still);
    const std::unique_ptr<MappedMatTrial> mapped = MappedMatTrial::open(fx.path, fx.spec);
    ASSERT_NE(mapped, nullptr);
    ASSERT_GT(mapped->frameCount(), 2 * 1500);  // streamAll's blocks: two workers
    const std::vector<double> first = streamAll(model, calibration, *mapped, false);
    const int after1 = countHugePageMappings();
    EXPECT_GT(after1, 0);  // the caller's own blocks, kept for its next trial
    for (int k = 0; k < 20; ++k) {
        const std::vector<double> again = streamAll(model, calibration, *mapped, false);
        ASSERT_EQ(again.size(), first.size());  // the same bits (NaN included)
        ASSERT_EQ(std::memcmp(again.data(), first.data(), first.size() * sizeof(double)), 0);
    }
    EXPECT_LE(countHugePageMappings(), after1) << "chunks of ended workers are still mapped";
}

TEST(MappedMatTrial, KinematicsInSeveralBlocksEqualTheImportedTrialBitForBit) {
    // The knee as shipped (three-marker frames, read as columns) and with its
    // shank fitted by least squares (a rule that reads rows of markers).
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "kinematics.mat");
    const std::string knee = test::readTextFile(test::sourcePath("models/knee_right.xml"));
    const std::string fitted = test::replaceFirst(
        knee, "<ThreeMarkerFrame origin=\"S2\" x_axis=\"S1\" xz_plane=\"S3\" min_angle_deg=\"1\"/>",
        "<ClusterFitFrame markers=\"S1 S2 S3\" origin=\"S2\" axis=\"S1\" plane=\"S3\"/>");
    ASSERT_NE(fitted, knee);
    test::writeTextFile(dir + "/fitted.xml", fitted);
    const MarkerTrial still = readMatTrial(test::sourcePath("examples/static_trial.mat"), {});
    const ImportedTrial imported = importTrial(fx.path, fx.spec, nullptr);
    const std::unique_ptr<MappedMatTrial> mapped = MappedMatTrial::open(fx.path, fx.spec);
    ASSERT_NE(mapped, nullptr);
    const MarkerTrialColumns inMemory(imported.trial);
    for (const std::string& modelFile :
         {test::sourcePath("models/knee_right.xml"), dir + "/fitted.xml"}) {
        const Model model = readModelFile(modelFile);
        const Calibration calibration = calcCalibration(model, still);
        checkClusterDistances(model, still, *mapped);  // plausible: the same clusters
        for (bool poses : {true, false}) {
            const std::vector<double> a = streamAll(model, calibration, inMemory, poses);
            const std::vector<double> b = streamAll(model, calibration, *mapped, poses);
            ASSERT_EQ(a.size(), b.size());
            long differing = 0, finite = 0;
            for (size_t k = 0; k < a.size(); ++k) {
                differing += !isSameBits(a[k], b[k]);
                finite += std::isfinite(a[k]);
            }
            EXPECT_EQ(differing, 0) << modelFile << ", poses " << poses;
            EXPECT_GT(finite, static_cast<long>(a.size()) / 2);  // mostly real angles, not NaN
        }
    }
}

// Resident kilobytes of the mapping that holds `address` (/proc/self/smaps).
long findMappingRssKb(const void* address) {
    std::ifstream smaps("/proc/self/smaps");
    const auto at = reinterpret_cast<std::uintptr_t>(address);
    bool inside = false;
    for (std::string line; std::getline(smaps, line);) {
        std::uintptr_t begin = 0, end = 0;
        if (std::sscanf(line.c_str(), "%lx-%lx ", &begin, &end) == 2) {
            inside = begin <= at && at < end;
        } else if (inside && line.rfind("Rss:", 0) == 0) {
            return std::stol(line.substr(4));
        }
    }
    return -1;
}

TEST(MappedMatTrial, ALargeFilesMarkersAndDigestAreReadNotMapped) {
    // 74,100 frames, over 8 MiB: the file is mapped for its headers and time
    // column, while its markers (a block of frames at a time, or a sample)
    // and its digest are read through the descriptor. The results are the
    // in-memory trial's bits, in blocks of 1500 on 2 threads.
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "long.mat", 300);
    std::shared_ptr<const MappedFile> again = MappedMatTrial::mapFile(fx.path, fx.spec);
    ASSERT_NE(again, nullptr);
    ASSERT_TRUE(again->isMapped());
    EXPECT_EQ(again->calcDigest(Checksum::Xxh3), calcFileDigest(fx.path, Checksum::Xxh3));
    EXPECT_EQ(again->calcDigest(Checksum::Sha256), calcFileDigest(fx.path, Checksum::Sha256));
    std::unique_ptr<MappedMatTrial> released = MappedMatTrial::open(fx.path, fx.spec, again);
    ASSERT_NE(released, nullptr);
    const ImportedTrial imported = importTrial(fx.path, fx.spec, nullptr);
    EXPECT_GE(expectSameSamples(imported.trial, *released), 1);
    // Single frames (the cluster check's samples) are read alone.
    long sampled = 0;
    for (int m = 0; m < imported.trial.markerCount(); ++m)
        for (long f = 0; f < imported.trial.frameCount(); f += 997) {
            double x = 0, y = 0, z = 0;
            released->fillColumns(m, f, 1, &x, &y, &z);
            const Eigen::Vector3d p = imported.trial.positions[m].col(f);
            sampled += isSameBits(x, p[0]) && isSameBits(y, p[1]) && isSameBits(z, p[2]);
        }
    EXPECT_EQ(sampled, imported.trial.markerCount() * ((imported.trial.frameCount() + 996) / 997));
    const MarkerTrialColumns inMemory(imported.trial);
    const Model model = readModelFile(test::sourcePath("models/knee_right.xml"));
    const Calibration calibration =
        calcCalibration(model, readMatTrial(test::sourcePath("examples/static_trial.mat"), {}));
    const std::vector<double> a = streamAll(model, calibration, inMemory, false);
    const std::vector<double> b = streamAll(model, calibration, *released, false);
    ASSERT_EQ(a.size(), b.size());
    long differing = 0;
    for (size_t k = 0; k < a.size(); ++k) differing += !isSameBits(a[k], b[k]);
    EXPECT_EQ(differing, 0);
    // After all that, the mapping holds its time pages and little more (the
    // headers' pages and what the kernel maps around them): not the markers.
    const long fileKb = static_cast<long>(again->size() / 1024);
    const long timeKb = static_cast<long>(imported.trial.time_s.size() * sizeof(double) / 1024);
    EXPECT_LT(findMappingRssKb(again->data()), timeKb + fileKb / 20);

    // The trial kept for the report: its time column, read in place, keeps
    // the mapping once the source and every other holder are gone, and only
    // the time pages (and those the markers share with them) stay mapped.
    const void* base = again->data();
    MarkerTrial kept = released->releaseTrial();
    EXPECT_GE(findMappingRssKb(base), timeKb * 9 / 10);
    const std::weak_ptr<const MappedFile> mapping = again;
    released.reset();
    again.reset();
    ASSERT_FALSE(mapping.expired());
    EXPECT_TRUE(kept.time_s.isInPlace());
    EXPECT_EQ(kept.time_s, imported.trial.time_s);  // read through the mapping
    // A change makes a column of its own; the one read in place is as it was.
    TimeColumn changed = kept.time_s;
    changed.push_back(kept.time_s.back() + 1);
    EXPECT_FALSE(changed.isInPlace());
    EXPECT_EQ(changed.size(), kept.time_s.size() + 1);
    EXPECT_TRUE(std::equal(kept.time_s.begin(), kept.time_s.end(), changed.begin()));
    EXPECT_TRUE(kept.time_s.isInPlace());
    // The column as the mapping's last holder, assigned from its own values:
    // they are copied before the mapping goes.
    const TimeColumn& own = kept.time_s;
    kept.time_s.assign(own.begin(), own.end());
    EXPECT_TRUE(mapping.expired());
    EXPECT_FALSE(kept.time_s.isInPlace());
    EXPECT_EQ(kept.time_s, imported.trial.time_s);
}

TEST(MappedMatTrial, ALargeFileCutShortDuringTheRunIsAnErrorNamingIt) {
    // Read through the descriptor, markers past a new end of the file are an
    // Error naming it, not a SIGBUS.
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "cut.mat", 300);
    const std::unique_ptr<MappedMatTrial> trial = MappedMatTrial::open(fx.path, fx.spec);
    ASSERT_NE(trial, nullptr);
    ASSERT_EQ(::truncate(fx.path.c_str(), 4096), 0);
    std::vector<double> x(2000), y(2000), z(2000);
    try {
        trial->fillColumns(0, 1000, 2000, x.data(), y.data(), z.data());
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.where().file, fx.path);
        EXPECT_NE(std::string(e.what()).find("got shorter"), std::string::npos) << e.what();
    }
}

TEST(MappedMatTrial, ALargeFilesMarkersTheModelDoesNotUseAreNotRead) {
    // The fixture's last variable is EXTRA, which the knee does not use. With
    // its z column cut off the file, the stream reads only what the model
    // asks for and gives the whole file's results.
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "extra.mat", 300);
    const ImportedTrial imported = importTrial(fx.path, fx.spec, nullptr);
    const std::unique_ptr<MappedMatTrial> trial = MappedMatTrial::open(fx.path, fx.spec);
    ASSERT_NE(trial, nullptr);
    const Model model = readModelFile(test::sourcePath("models/knee_right.xml"));
    const Calibration calibration =
        calcCalibration(model, readMatTrial(test::sourcePath("examples/static_trial.mat"), {}));
    const std::vector<double> whole =
        streamAll(model, calibration, MarkerTrialColumns(imported.trial), false);
    const auto size = std::filesystem::file_size(fx.path);
    const auto n = static_cast<std::uintmax_t>(imported.trial.frameCount());
    ASSERT_EQ(::truncate(fx.path.c_str(), static_cast<off_t>(size - 8 * n)), 0);
    const std::vector<double> cut = streamAll(model, calibration, *trial, false);
    ASSERT_EQ(whole.size(), cut.size());
    long differing = 0;
    for (size_t k = 0; k < whole.size(); ++k) differing += !isSameBits(whole[k], cut[k]);
    EXPECT_EQ(differing, 0);
    // EXTRA itself is past the new end.
    std::vector<double> x(100), y(100), z(100);
    EXPECT_THROW(trial->fillColumns(trial->getTrial().findMarker("EXTRA"), 0, 100, x.data(),
                                    y.data(), z.data()),
                 Error);
}

TEST(MappedMatTrial, AFailureInABlockOrInTheSinkStopsEveryWorkerAndIsRethrown) {
    // On 2 and 3 threads, blocks of 1500 frames: the sink's own exception at
    // its 6th block, and a worker's read error (the file cut short under it,
    // in block 20), come out of the stream; the blocks handed on before are
    // in frame order.
    const std::string dir = test::makeTestDir();
    const Model model = readModelFile(test::sourcePath("models/knee_right.xml"));
    const Calibration calibration =
        calcCalibration(model, readMatTrial(test::sourcePath("examples/static_trial.mat"), {}));
    for (const int threads : {2, 3}) {
        SCOPED_TRACE(std::to_string(threads) + " threads");
        const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "fail.mat", 300);
        const std::unique_ptr<MappedMatTrial> trial = MappedMatTrial::open(fx.path, fx.spec);
        ASSERT_NE(trial, nullptr);
        std::vector<long> seen;
        auto inOrder = [&] {
            for (size_t k = 0; k < seen.size(); ++k)
                if (seen[k] != static_cast<long>(k) * 1500) return false;
            return true;
        };
        EXPECT_THROW(streamTrialKinematics(model, calibration, *trial, StreamOptions{1500, threads},
                                           [&](const KinematicsBlock& b) {
                                               if (seen.size() == 5) throw std::logic_error("sink");
                                               seen.push_back(b.begin);
                                           }),
                     std::logic_error);
        EXPECT_EQ(seen.size(), 5u);
        EXPECT_TRUE(inOrder());
        seen.clear();
        // Cut inside the z column of the last marker the model uses, at
        // frame 30,000: EXTRA (unused) follows it in the file, and its array
        // element starts 48 bytes before its name (tag, flags, dimensions,
        // the name's tag). Blocks 0-19 can be read, block 20 cannot.
        const auto n = static_cast<std::uintmax_t>(trial->frameCount());
        const std::string bytes = test::readTextFile(fx.path);
        const std::size_t name = bytes.find(std::string("EXTRA\0\0\0", 8));
        ASSERT_NE(name, std::string::npos);
        const std::uintmax_t extraAt = name - 48;
        std::uint32_t tag[2];
        std::memcpy(tag, bytes.data() + extraAt, 8);
        ASSERT_EQ(tag[0], 14u);  // miMATRIX
        ASSERT_EQ(tag[1], 56 + 24 * n);
        ASSERT_EQ(::truncate(fx.path.c_str(), static_cast<off_t>(extraAt - (n - 30000) * 8)), 0);
        EXPECT_THROW(
            streamTrialKinematics(model, calibration, *trial, StreamOptions{1500, threads},
                                  [&](const KinematicsBlock& b) { seen.push_back(b.begin); }),
            Error);
        // Before block 20 fails, the earlier ones come through (each thread
        // has at most three in flight: two buffers and the block it reads).
        EXPECT_LE(seen.size(), 20u);
        EXPECT_GE(seen.size(), 20u - 3 * static_cast<unsigned>(threads));
        EXPECT_TRUE(inOrder());
    }
}

TEST(MappedMatTrial, OpensOnlyWhatItCanReadInPlace) {
    const std::string dir = test::makeTestDir();
    const MappedFixture zlib = writeFixture(dir, MAT_COMPRESSION_ZLIB, "zlib.mat");
    EXPECT_EQ(MappedMatTrial::open(zlib.path, zlib.spec), nullptr);
    const MappedFixture plain = writeFixture(dir, MAT_COMPRESSION_NONE, "plain.mat");
    ImportSpec gaps = plain.spec;
    gaps.processing.gapFillMaxFrames = 10;
    EXPECT_EQ(MappedMatTrial::open(plain.path, gaps), nullptr);
    ImportSpec lowpass = plain.spec;
    lowpass.processing.lowpassCutoff_hz = 6;
    EXPECT_EQ(MappedMatTrial::open(plain.path, lowpass), nullptr);
    EXPECT_EQ(MappedMatTrial::open(test::sourcePath("examples/jump_dynamic.trc"), {}), nullptr);
    EXPECT_NE(MappedMatTrial::open(plain.path, plain.spec), nullptr);
    // Shorter than a .mat header, or empty: mapped or not, never read in place.
    test::writeTextFile(dir + "/short.mat", "MATLAB 5.0 MAT-file");
    EXPECT_EQ(MappedMatTrial::open(dir + "/short.mat", plain.spec), nullptr);
    test::writeTextFile(dir + "/empty.mat", "");
    EXPECT_EQ(MappedMatTrial::open(dir + "/empty.mat", plain.spec), nullptr);
}

TEST(MappedMatTrial, ASmallFileIsReadIntoABufferTheNextFileReuses) {
    // Under 8 MiB a file is read whole, not mapped (a batch's subjects); the
    // buffer of a file that is done serves the next one, so no new memory is
    // touched for it. The long fixture (over 8 MiB) is mapped.
    const std::string dir = test::makeTestDir();
    const MappedFixture a = writeFixture(dir, MAT_COMPRESSION_NONE, "a.mat");
    const MappedFixture b = writeFixture(dir, MAT_COMPRESSION_NONE, "b.mat", kRepeats, "cm");
    std::shared_ptr<const MappedFile> file = MappedMatTrial::mapFile(a.path, a.spec);
    ASSERT_NE(file, nullptr);
    EXPECT_FALSE(file->isMapped());
    EXPECT_EQ(file->calcDigest(Checksum::Xxh3), calcFileDigest(a.path, Checksum::Xxh3));
    const unsigned char* bytes = file->data();
    std::unique_ptr<MappedMatTrial> trialA = MappedMatTrial::open(a.path, a.spec, file);
    ASSERT_NE(trialA, nullptr);
    EXPECT_GE(expectSameSamples(importTrial(a.path, a.spec, nullptr).trial, *trialA), 1);
    // While trial A's markers hold the buffer, the next file gets another.
    std::shared_ptr<const MappedFile> other = MappedMatTrial::mapFile(b.path, b.spec);
    EXPECT_NE(other->data(), bytes);
    const unsigned char* otherBytes = other->data();
    other.reset();
    MarkerTrial kept = trialA->releaseTrial();
    file.reset();
    EXPECT_FALSE(kept.time_s.isInPlace());  // the trial kept for the report holds no buffer
    std::shared_ptr<const MappedFile> stillOther = MappedMatTrial::mapFile(b.path, b.spec);
    EXPECT_EQ(stillOther->data(), otherBytes);  // B's buffer, reused: A's is still trial A's
    stillOther.reset();
    trialA.reset();
    // A's buffer is free again with trial A gone (B's too): the next file
    // reads into one of them, and B's bytes are B's whatever it held before.
    const std::shared_ptr<const MappedFile> again = MappedMatTrial::mapFile(b.path, b.spec);
    EXPECT_TRUE(again->data() == bytes || again->data() == otherBytes);
    EXPECT_EQ(again->calcDigest(Checksum::Xxh3), calcFileDigest(b.path, Checksum::Xxh3));
    const std::unique_ptr<MappedMatTrial> trialB = MappedMatTrial::open(b.path, b.spec, again);
    ASSERT_NE(trialB, nullptr);
    EXPECT_GE(expectSameSamples(importTrial(b.path, b.spec, nullptr).trial, *trialB), 1);

    const MappedFixture big = writeFixture(dir, MAT_COMPRESSION_NONE, "big.mat", 300);
    const std::shared_ptr<const MappedFile> mapped = MappedMatTrial::mapFile(big.path, big.spec);
    ASSERT_NE(mapped, nullptr);
    EXPECT_GE(mapped->size(), 8u << 20);
    EXPECT_TRUE(mapped->isMapped());
}

TEST(MappedMatTrial, AMarkerMapThatMergesTwoMarkersIsTheImportsError) {
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "merge.mat");
    ImportSpec spec = fx.spec;
    spec.markerMap.emplace_back("EXTRA", "T1");
    test::expectError([&] { MappedMatTrial::open(fx.path, spec); },
                      {"merge.mat", "two markers of the trial are named 'T1'"});
    test::expectError([&] { importTrial(fx.path, spec, nullptr); },
                      {"merge.mat", "two markers of the trial are named 'T1'"});
}

TEST(MappedMatTrial, TheSetupRateAppliesAsInTheImport) {
    // The fixture's time steps by 0.01 s and it declares no rate.
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "rate.mat");
    ImportSpec spec = fx.spec;
    spec.rate_hz = 100;
    spec.rateWhere = {"setup.xml", 5, "rate_hz", -1};
    const MarkerTrial mapped = MappedMatTrial::open(fx.path, spec)->releaseTrial();
    const MarkerTrial imported = importTrial(fx.path, spec, nullptr).trial;
    EXPECT_EQ(mapped.rate_hz, 100.0);
    EXPECT_EQ(mapped.rateSource, "setup rate_hz");
    EXPECT_EQ(imported.rateSource, "setup rate_hz");
    spec.rate_hz = 50;
    test::expectError([&] { MappedMatTrial::open(fx.path, spec); },
                      {"setup.xml:5", "the setup gives", "rate.mat", "50 Hz"});
    test::expectError([&] { importTrial(fx.path, spec, nullptr); },
                      {"setup.xml:5", "the setup gives", "rate.mat", "50 Hz"});
}

// The bundled static trial as the fixture's lab and unit would hold it.
void writeStaticFixture(const std::string& path, const SimTK::Rotation& R_LabFile) {
    const MarkerTrial still = readMatTrial(test::sourcePath("examples/static_trial.mat"), {});
    const Eigen::Matrix3d R = toEigen(R_LabFile);
    MatWriter mat(path, MAT_COMPRESSION_NONE);
    mat.write("time", Eigen::MatrixXd::Zero(1, 1));
    for (int m = 0; m < still.markerCount(); ++m) {
        const Eigen::Vector3d p = still.positions[m].col(0);
        mat.write(still.labels[m], 1000.0 * (R.transpose() * p).transpose());
    }
}

// <dir>/setup.xml: subject s01 with <dir>/static.mat (written here) and the
// trial `fx`, its markers mapped to the knee model's names.
void writeOneSubjectSetup(const std::string& dir, const MappedFixture& fx) {
    writeStaticFixture(dir + "/static.mat", fx.spec.R_LabFile);
    std::string map;
    for (const auto& [from, to] : fx.spec.markerMap)
        map += "    <Map from=\"" + from + "\" to=\"" + to + "\"/>\n";
    test::writeTextFile(dir + "/setup.xml",
                        "<JointkinSetup format_version=\"1\">\n  <JointkinModel file=\"" +
                            test::sourcePath("models/knee_right.xml") +
                            "\"/>\n  <Input lab_axes=\"y-up\"/>\n  <Output path=\"" + dir +
                            "/unused.h5\"/>\n  <MarkerMap>\n" + map +
                            "  </MarkerMap>\n  <Subject id=\"s01\">\n    <Static path=\"" + dir +
                            "/static.mat\"/>\n    <Trial path=\"" + fx.path +
                            "\"/>\n  </Subject>\n</JointkinSetup>\n");
}

TEST(MappedMatTrial, AWrongUnitFoundBesideTheKernelIsTheRunsError) {
    // 74,100 frames in mm declared as m: with a core to spare the cluster
    // check runs beside the kernel, and its error is the run's, with no file.
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "long.mat", 300, "m");
    writeOneSubjectSetup(dir, fx);
    const std::string out = dir + "/out.h5";
    const test::CliResult run = test::runCli(
        {"run", dir + "/setup.xml", "--out", out, "--quiet", "--jobs", "1", "--threads", "2"});
    EXPECT_NE(run.exitCode, 0);
    EXPECT_NE(run.err.find(fx.path + ": segment 'thigh'"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("looks like mm read as m"), std::string::npos) << run.err;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(MappedMatTrial, ARunOfTheMappedFileEqualsARunOfItsCompressedCopy) {
    // The run maps the uncompressed trial and reads the compressed one into
    // memory (MappedMatTrial::open refuses it): every dataset and the rate
    // of the two trials must be the same bits, poses included.
    // 49,400 frames: over 8 MiB, so the plain file is mapped, and, as the
    // first subject's first trial, opened and hashed ahead (openTrialAhead).
    const std::string dir = test::makeTestDir();
    const MappedFixture plain = writeFixture(dir, MAT_COMPRESSION_NONE, "run_plain.mat", 200);
    const MappedFixture zlib = writeFixture(dir, MAT_COMPRESSION_ZLIB, "run_zlib.mat", 200);
    ASSERT_GT(std::filesystem::file_size(plain.path), 8u << 20);
    ASSERT_NE(MappedMatTrial::open(plain.path, plain.spec), nullptr);
    ASSERT_EQ(MappedMatTrial::open(zlib.path, zlib.spec), nullptr);
    writeStaticFixture(dir + "/static.mat", plain.spec.R_LabFile);
    std::string map;
    for (const auto& [from, to] : plain.spec.markerMap)
        map += "    <Map from=\"" + from + "\" to=\"" + to + "\"/>\n";
    std::string subjects;
    for (const auto& [id, path] :
         {std::pair<std::string, std::string>{"mapped", plain.path}, {"read", zlib.path}})
        subjects += "  <Subject id=\"" + id + "\">\n    <Static path=\"" + dir +
                    "/static.mat\"/>\n    <Trial path=\"" + path +
                    "\" name=\"long\"/>\n  </Subject>\n";
    test::writeTextFile(dir + "/setup.xml",
                        "<JointkinSetup format_version=\"1\">\n  <JointkinModel file=\"" +
                            test::sourcePath("models/knee_right.xml") +
                            "\"/>\n  <Input lab_axes=\"y-up\"/>\n  <Output path=\"" + dir +
                            "/unused.h5\" poses=\"true\"/>\n  <MarkerMap>\n" + map +
                            "  </MarkerMap>\n" + subjects + "</JointkinSetup>\n");
    const std::string out = dir + "/out.h5";
    // One subject at a time on two threads: the digests and the cluster
    // checks run beside the kernel; `mapped`'s digest from its descriptor,
    // begun before the output file is created.
    const test::CliResult run = test::runCli({"run", dir + "/setup.xml", "--out", out, "--poses",
                                              "--quiet", "--jobs", "1", "--threads", "2"});
    ASSERT_EQ(run.exitCode, 0) << run.out << run.err;
    const test::H5Id file = test::openFile(out);
    ASSERT_TRUE(file.isValid());
    const std::string a = "subjects/mapped/trials/long/", b = "subjects/read/trials/long/";
    for (const char* set : {"time", "joints/knee/grood_suntay", "joints/knee/cardan_zyx",
                            "segments/thigh/X_GcsAcs", "segments/shank/X_GcsAcs"}) {
        const std::vector<double> x = test::readDoubles(file.get(), a + set);
        const std::vector<double> y = test::readDoubles(file.get(), b + set);
        ASSERT_EQ(x.size(), y.size()) << set;
        ASSERT_EQ(x.size() % 4940, 0u) << set;
        long differing = 0, finite = 0;
        for (size_t k = 0; k < x.size(); ++k) {
            differing += !isSameBits(x[k], y[k]);
            finite += std::isfinite(x[k]);
        }
        EXPECT_EQ(differing, 0) << set;
        EXPECT_GT(finite, static_cast<long>(x.size()) / 2) << set;  // real angles, not NaN
    }
    for (const char* set :
         {"joints/knee/flags", "joints/knee/valid", "segments/thigh/flags", "segments/shank/flags"})
        EXPECT_EQ(test::readBytes(file.get(), a + set), test::readBytes(file.get(), b + set))
            << set;
    EXPECT_EQ(test::readDoublesAttribute(file.get(), a, "rate_hz"),
              test::readDoublesAttribute(file.get(), b, "rate_hz"));
    // Each file's digest is the one of its bytes read from disk
    // (calcFileDigest: xxhsum's, checksum_test), mapped or not.
    EXPECT_EQ(test::readStringAttribute(file.get(), a, "source_xxh3"),
              jointkin::calcFileDigest(plain.path, jointkin::Checksum::Xxh3));
    EXPECT_EQ(test::readStringAttribute(file.get(), b, "source_xxh3"),
              jointkin::calcFileDigest(zlib.path, jointkin::Checksum::Xxh3));
    EXPECT_EQ(test::readStringAttribute(file.get(), "subjects/mapped", "static_xxh3"),
              jointkin::calcFileDigest(dir + "/static.mat", jointkin::Checksum::Xxh3));
}

// runSetup() of dir/setup.xml (writeOneSubjectSetup) into `out` on two
// threads, one subject at a time, given `ahead`.
RunReport runWithAhead(const std::string& dir, const std::string& out,
                       std::shared_ptr<TrialOpenedAhead> ahead) {
    Setup setup = readSetupFile(dir + "/setup.xml");
    setup.outputPath = out;
    RunOptions options;
    options.threads = 2;
    options.jobs = 1;
    options.trialAhead = std::move(ahead);
    return runSetup(setup, "jointkin run (test)", {}, options);
}

// A copy of `from` put at `to` by a rename, as an editor or a copy tool
// saves a file: a new file there, the one opened before left as it was.
void replaceFile(const std::string& from, const std::string& to) {
    std::filesystem::copy_file(from, to + ".new",
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::rename(to + ".new", to);
}

TEST(MappedMatTrial, ATrialBegunAheadByTheCallerIsTheRunsTrial) {
    // `jointkin run --model ... --trial T` begins T's digest before it reads
    // the model (beginTrialAhead). To show that the run takes that trial,
    // its file and its digest, another file is renamed to T's path once the
    // digest is done: the run still reads the file opened ahead, records
    // their digest (the one of the file read from disk before), and its
    // angles are the bits of a run of the original file.
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "ahead.mat", 300);
    const MappedFixture other = writeFixture(dir, MAT_COMPRESSION_NONE, "other.mat", 299);
    writeOneSubjectSetup(dir, fx);
    std::filesystem::copy_file(fx.path, dir + "/original.mat");
    const std::string ownDigest = calcFileDigest(fx.path, Checksum::Xxh3);
    ASSERT_NE(calcFileDigest(other.path, Checksum::Xxh3), ownDigest);
    const RunReport without = runWithAhead(dir, dir + "/own.h5", nullptr);
    ASSERT_EQ(without.countFailed(), 0) << without.subjects.at(0).error;

    const std::shared_ptr<TrialOpenedAhead> ahead = beginTrialAhead(fx.path, Checksum::Xxh3);
    ASSERT_NE(ahead, nullptr);
    EXPECT_EQ(ahead->digest.get(), ownDigest);
    replaceFile(other.path, fx.path);
    const RunReport withAhead = runWithAhead(dir, dir + "/ahead.h5", ahead);
    ASSERT_EQ(withAhead.countFailed(), 0) << withAhead.subjects.at(0).error;
    EXPECT_FALSE(ahead->stop.load());  // taken, not stopped
    const test::H5Id a = test::openFile(dir + "/ahead.h5"), b = test::openFile(dir + "/own.h5");
    const std::string trial = "subjects/s01/trials/ahead/";
    EXPECT_EQ(test::readStringAttribute(a.get(), trial, "source_xxh3"), ownDigest);
    EXPECT_EQ(test::readStringAttribute(b.get(), trial, "source_xxh3"), ownDigest);
    for (const char* set : {"joints/knee/grood_suntay", "joints/knee/cardan_zyx"}) {
        const std::vector<double> x = test::readDoubles(a.get(), trial + set);
        const std::vector<double> y = test::readDoubles(b.get(), trial + set);
        ASSERT_EQ(x.size(), 3u * 74100) << set;
        ASSERT_EQ(x.size(), y.size());
        long differing = 0;
        for (size_t k = 0; k < x.size(); ++k) differing += !isSameBits(x[k], y[k]);
        EXPECT_EQ(differing, 0) << set;
    }

    // Run again on the finished file, the original back at T's path while
    // the digest is begun and the other file there when the run checks:
    // the resume check takes the digest begun ahead instead of hashing the
    // trial again, and the subject is taken. No subject is left to compute,
    // so that digest is then stopped.
    replaceFile(dir + "/original.mat", fx.path);
    const std::shared_ptr<TrialOpenedAhead> again = beginTrialAhead(fx.path, Checksum::Xxh3);
    ASSERT_NE(again, nullptr);
    EXPECT_EQ(again->digest.get(), ownDigest);
    replaceFile(other.path, fx.path);
    const RunReport resumed = runWithAhead(dir, dir + "/ahead.h5", again);
    ASSERT_EQ(resumed.subjects.size(), 1u);
    EXPECT_TRUE(resumed.subjects[0].resumed) << resumed.subjects[0].notResumedBecause;
    EXPECT_TRUE(again->stop.load());
}

TEST(MappedMatTrial, ATrialBegunAheadThatNoSubjectReadsIsStopped) {
    // Another file, or the setup's trial with another checksum: the run
    // stops that hash (within 128 KiB) and hashes its own trial.
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "own.mat", 300);
    const MappedFixture other = writeFixture(dir, MAT_COMPRESSION_NONE, "other.mat", 300);
    writeOneSubjectSetup(dir, fx);
    const std::string ownDigest = calcFileDigest(fx.path, Checksum::Xxh3);
    for (const auto& [path, checksum] :
         {std::pair<std::string, Checksum>{other.path, Checksum::Xxh3},
          {fx.path, Checksum::Sha256}}) {
        const std::shared_ptr<TrialOpenedAhead> ahead = beginTrialAhead(path, checksum);
        ASSERT_NE(ahead, nullptr);
        const std::string out = dir + "/out_" + toString(checksum) + ".h5";
        const RunReport report = runWithAhead(dir, out, ahead);
        ASSERT_EQ(report.countFailed(), 0);
        EXPECT_TRUE(ahead->stop.load()) << path << " " << toString(checksum);
        const test::H5Id file = test::openFile(out);
        EXPECT_EQ(test::readStringAttribute(file.get(), "subjects/s01/trials/own/", "source_xxh3"),
                  ownDigest);
    }
}

// The CPUs the calling thread may run on.
std::vector<int> listOwnCpus() {
    cpu_set_t set;
    CPU_ZERO(&set);
    sched_getaffinity(0, sizeof set, &set);
    std::vector<int> cpus;
    for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) cpus.push_back(c);
    return cpus;
}

TEST(MappedMatTrial, ATrialBegunAheadKeepsItsCallerOnItsCpuUntilTheRunBegins) {
    // Where the run places threads (forced here), beginTrialAhead() puts
    // the digest on another CPU and keeps the caller on its own until
    // runSetup() begins, which gives the caller its CPUs back; a trial
    // dropped unused gives them back too.
    const std::vector<int> before = listOwnCpus();
    if (before.size() < 2) GTEST_SKIP() << "one CPU: no plan to make";
    setenv("JOINTKIN_PIN_THREADS", "1", 1);
    struct Unset {
        ~Unset() { unsetenv("JOINTKIN_PIN_THREADS"); }
    } unset;
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "held.mat", 300);
    writeOneSubjectSetup(dir, fx);
    {
        std::shared_ptr<TrialOpenedAhead> ahead = beginTrialAhead(fx.path, Checksum::Xxh3);
        ASSERT_NE(ahead, nullptr);
        EXPECT_EQ(listOwnCpus().size(), 1u);
        const RunReport report = runWithAhead(dir, dir + "/held.h5", ahead);
        EXPECT_EQ(report.countFailed(), 0);
        EXPECT_EQ(listOwnCpus(), before) << "the run left its caller pinned";
    }
    {
        std::shared_ptr<TrialOpenedAhead> unused = beginTrialAhead(fx.path, Checksum::Xxh3);
        ASSERT_NE(unused, nullptr);
        EXPECT_EQ(listOwnCpus().size(), 1u);
        unused.reset();
        EXPECT_EQ(listOwnCpus(), before) << "a trial dropped unused left its caller pinned";
    }
}

TEST(MappedMatTrial, NoTrialIsBegunAheadWhereTheRunWouldNotMapIt) {
    const std::string dir = test::makeTestDir();
    // Under 8 MiB a file is read whole and hashed in less time than a thread
    // takes to start; a file not there, or of another format, is the run's
    // to report.
    const MappedFixture small = writeFixture(dir, MAT_COMPRESSION_NONE, "small.mat", 13);
    ASSERT_LT(std::filesystem::file_size(small.path), 8u << 20);
    EXPECT_EQ(beginTrialAhead(small.path, Checksum::Xxh3), nullptr);
    EXPECT_EQ(beginTrialAhead(dir + "/missing.mat", Checksum::Xxh3), nullptr);
    test::writeTextFile(dir + "/trial.trc", "PathFileType\t4\t(X/Y/Z)\ttrial.trc\n");
    EXPECT_EQ(beginTrialAhead(dir + "/trial.trc", Checksum::Xxh3), nullptr);
}

TEST(MappedMatTrial, ThreadsPlacedByTheRunGiveTheSameFile) {
    // A subject on two threads, its threads placed by the run
    // (JOINTKIN_PIN_THREADS=1, support/core_plan.h: the digest, the cluster
    // check and the second block worker on one core, held back until the
    // digest ends) and by the kernel (=0): the same datasets to the bit and
    // the same digest. 66,690 frames: the trial is mapped, hashed ahead and
    // computed by two block workers (from 65,536 frames).
    if (jointkin::countUsableCores() < 2) GTEST_SKIP() << "one CPU allowed: nothing to place";
    const std::string dir = test::makeTestDir();
    const MappedFixture fx = writeFixture(dir, MAT_COMPRESSION_NONE, "long.mat", 270);
    writeOneSubjectSetup(dir, fx);
    std::map<std::string, std::string> outs;
    for (const char* pin : {"1", "0"}) {
        setenv("JOINTKIN_PIN_THREADS", pin, 1);
        outs[pin] = dir + "/out_" + pin + ".h5";
        const test::CliResult run = test::runCli(
            {"run", dir + "/setup.xml", "--out", outs[pin], "--quiet", "--threads", "2"});
        unsetenv("JOINTKIN_PIN_THREADS");
        ASSERT_EQ(run.exitCode, 0) << pin << ": " << run.out << run.err;
    }
    const test::H5Id placed = test::openFile(outs["1"]), free = test::openFile(outs["0"]);
    ASSERT_TRUE(placed.isValid() && free.isValid());
    const std::string at = "subjects/s01/trials/long/";
    for (const char* set : {"time", "joints/knee/grood_suntay", "joints/knee/cardan_zyx"}) {
        const std::vector<double> x = test::readDoubles(placed.get(), at + set);
        const std::vector<double> y = test::readDoubles(free.get(), at + set);
        ASSERT_EQ(x.size(), y.size()) << set;
        ASSERT_GE(x.size(), 66690u) << set;
        long differing = 0, finite = 0;
        for (size_t k = 0; k < x.size(); ++k) {
            differing += !isSameBits(x[k], y[k]);
            finite += std::isfinite(x[k]);
        }
        EXPECT_EQ(differing, 0) << set;
        EXPECT_GT(finite, static_cast<long>(x.size()) / 2) << set;
        // And the angles against the input's own structure: the trial
        // repeats the example's 247 frames, so after its gaps (to frame
        // 3100) every frame's angles are the bits of the frame 247 before;
        // a block of the placed run written to the wrong rows breaks that.
        if (std::string(set) == "time") continue;
        const size_t width = x.size() / 66690, period = 247 * width;
        long unlike = 0;
        for (size_t k = (3100 + 2 * 247) * width; k + width < x.size(); ++k)
            unlike += !isSameBits(x[k], x[k - period]);
        EXPECT_EQ(unlike, 0) << set;
    }
    for (const char* set : {"joints/knee/flags", "joints/knee/valid", "segments/thigh/flags"})
        EXPECT_EQ(test::readBytes(placed.get(), at + set), test::readBytes(free.get(), at + set))
            << set;
    EXPECT_EQ(test::readStringAttribute(placed.get(), at, "source_xxh3"),
              jointkin::calcFileDigest(fx.path, jointkin::Checksum::Xxh3));
    EXPECT_EQ(test::readStringAttribute(free.get(), at, "source_xxh3"),
              jointkin::calcFileDigest(fx.path, jointkin::Checksum::Xxh3));
}

}  // namespace
