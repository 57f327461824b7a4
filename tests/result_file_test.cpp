// The HDF5 result file (docs/hdf5-layout.md), read back with the HDF5 C API as
// an independent reader: layout, shapes, attributes, values, provenance and the
// temporary-name-then-rename rule.
//
// The run is the bundled right-knee model on a synthetic subject: the static
// trial is the source document's table (SPEC.md) in metres, the dynamic trial
// moves the whole leg rigidly and flexes the shank about the knee centre, with
// one frame lacking T1.
#include "jointkin/result_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/kinematics_block.h"
#include "jointkin/model_xml.h"
#include "jointkin/version.h"
#include "support/h5_reader.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace jointkin {
namespace {

using jointkin::test::kNaN;
const double kDegPerRad = 180 / SimTK::Pi;
/// Written angles are the library's radians times one constant: a few ulps.
constexpr double kWrittenAngle_deg = test::tol::kRoundoff;
/// A position through two stored transforms (one inverted): rounding of
/// metre-sized values, a few 1e-16 each.
constexpr double kRebuiltPosition_m = 1e-12;

// ---------------------------------------------------------------------------
// Synthetic subject.

using jointkin::test::H5Id;
using jointkin::test::hasLink;
using jointkin::test::kStaticMarkers_mm;
using jointkin::test::NamedPoint;
using jointkin::test::openFile;
using jointkin::test::readBytes;
using jointkin::test::readDoubles;
using jointkin::test::readDoublesAttribute;
using jointkin::test::readIntsAttribute;
using jointkin::test::readShape;
using jointkin::test::readStringAttribute;
using jointkin::test::readStringDataset;
using jointkin::test::readStringsAttribute;

SimTK::Vec3 findStaticMarker_m(const std::string& name) {
    for (const NamedPoint& p : kStaticMarkers_mm)
        if (name == p.name) return SimTK::Vec3(p.x_mm, p.y_mm, p.z_mm) * 1e-3;
    ADD_FAILURE() << "no static marker " << name;
    return SimTK::Vec3(kNaN);
}

MarkerTrial makeStaticTrial(const std::string& sourceFile) {
    MarkerTrial trial;
    trial.sourceFile = sourceFile;
    trial.fileUnit = LengthUnit::Millimetre;
    trial.unitSource = "file";
    trial.time_s = {0};
    for (const NamedPoint& p : kStaticMarkers_mm) {
        Eigen::Matrix3Xd positions(3, 1);
        positions << p.x_mm * 1e-3, p.y_mm * 1e-3, p.z_mm * 1e-3;
        trial.addMarker(p.name, positions);
    }
    return trial;
}

constexpr int kDynamicFrames = 6;
constexpr int kFrameWithoutT1 = 3;

// Frame f: the leg turns by 3 deg per frame about a tilted axis and shifts;
// the shank also flexes by 10 deg per frame about the lab x axis through the
// knee centre (midpoint of the epicondyles). Each returns the rigid motion
// that carries the segment's static points (m, Gcs) to frame f.
SimTK::Transform calcThighMotion(int f) {
    const SimTK::Rotation R(3.0 * f / kDegPerRad, SimTK::UnitVec3(0.2, 0.3, 1));
    return SimTK::Transform(R, SimTK::Vec3(0.01 * f, -0.02 * f, 0.005 * f));
}

SimTK::Transform calcShankMotion(int f) {
    const SimTK::Vec3 kjc = (findStaticMarker_m("LAT_KNEE") + findStaticMarker_m("MED_KNEE")) / 2;
    const SimTK::Rotation R_flex(-10.0 * f / kDegPerRad, SimTK::XAxis);
    const SimTK::Transform X_flex(R_flex, kjc - R_flex * kjc);  // fixes the knee centre
    return calcThighMotion(f) * X_flex;
}

MarkerTrial makeDynamicTrial(const std::string& sourceFile) {
    MarkerTrial trial;
    trial.sourceFile = sourceFile;
    trial.fileUnit = LengthUnit::Millimetre;
    trial.unitSource = "file";
    for (int f = 0; f < kDynamicFrames; ++f) trial.time_s.push_back(0.01 * f);
    for (const char* name : {"T1", "T2", "T3", "S1", "S2", "S3"}) {
        const bool isThigh = name[0] == 'T';
        Eigen::Matrix3Xd positions(3, kDynamicFrames);
        for (int f = 0; f < kDynamicFrames; ++f) {
            const SimTK::Vec3 p =
                (isThigh ? calcThighMotion(f) : calcShankMotion(f)) * findStaticMarker_m(name);
            positions.col(f) << p[0], p[1], p[2];
        }
        if (std::string(name) == "T1") positions.col(kFrameWithoutT1).setConstant(kNaN);
        trial.addMarker(name, positions);
    }
    return trial;
}

using Shape = std::vector<hsize_t>;

/// Both NaN, or within `tolerance`.
::testing::AssertionResult isSameValue(double got, double expected, double tolerance) {
    if (std::isnan(got) && std::isnan(expected)) return ::testing::AssertionSuccess();
    if (std::abs(got - expected) <= tolerance) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "got " << got << ", expected " << expected;
}

/// `values[16 * f ...]` is the row-major [R p; 0 0 0 1] of X, exactly; a
/// missing pose (NaN) is sixteen NaNs.
void expectPose(const std::vector<double>& values, size_t f, const SimTK::Transform& X,
                const std::string& what) {
    ASSERT_GE(values.size(), 16 * (f + 1)) << what;
    const double* m = values.data() + 16 * f;
    const SimTK::Mat33& R = X.R().asMat33();
    if (std::isnan(X.p()[0])) {
        for (int i = 0; i < 16; ++i) EXPECT_TRUE(std::isnan(m[i])) << what << " element " << i;
        return;
    }
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            EXPECT_TRUE(isSameValue(m[4 * r + c], R(r, c), 0)) << what << " R" << r << c;
        EXPECT_TRUE(isSameValue(m[4 * r + 3], X.p()[r], 0)) << what << " p" << r;
    }
    EXPECT_EQ(m[12], 0) << what;
    EXPECT_EQ(m[13], 0) << what;
    EXPECT_EQ(m[14], 0) << what;
    EXPECT_EQ(m[15], 1) << what;
}

/// Names of the entries of `folder` that contain ".partial-".
std::vector<std::string> findPartialFiles(const std::string& folder) {
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(folder))
        if (e.path().filename().string().find(".partial-") != std::string::npos)
            names.push_back(e.path().filename().string());
    return names;
}

// ---------------------------------------------------------------------------

class ResultFileTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = test::makeTestDir();
        modelPath_ = test::sourcePath("models/knee_right.xml");
        model_ = readModelFile(modelPath_);
        // Stand-ins for the trial files, for the provenance checksums.
        staticPath_ = dir_ + "/static.trc";
        dynamicPath_ = dir_ + "/jump.trc";
        test::writeTextFile(staticPath_, "");
        test::writeTextFile(dynamicPath_, "abc");
        static_ = std::make_unique<MarkerTrial>(makeStaticTrial(staticPath_));
        dynamic_ = std::make_unique<MarkerTrial>(makeDynamicTrial(dynamicPath_));

        subject_.id = "s01";
        subject_.staticSource = {staticPath_, calcFileDigest(staticPath_, Checksum::Xxh3)};
        subject_.staticMarkers = static_.get();
        subject_.calibration = calcCalibration(model_, *static_);
        TrialResult trial;
        trial.name = "jump";
        trial.source = {dynamicPath_, calcFileDigest(dynamicPath_, Checksum::Xxh3)};
        trial.markers = dynamic_.get();
        trial.kinematics = calcTrialKinematics(model_, subject_.calibration, *dynamic_);
        subject_.trials.push_back(std::move(trial));
    }

    InputFile getModelSource() const { return {modelPath_, calcFileSha256(modelPath_)}; }

    /// Writes the subject to <test dir>/<name> and commits.
    std::string writeCommitted(const std::string& name, const ResultOptions& options = {}) {
        const std::string path = dir_ + "/" + name;
        ResultFile out(path, model_, getModelSource(), options);
        out.writeSubject(subject_);
        out.commit();
        return path;
    }

    const TrialKinematics& getKinematics() const { return subject_.trials[0].kinematics; }

    static ResultOptions makePosesOptions() {
        ResultOptions options;
        options.writePoses = true;
        return options;
    }

    std::string dir_, modelPath_, staticPath_, dynamicPath_;
    Model model_;
    std::unique_ptr<MarkerTrial> static_, dynamic_;
    SubjectResult subject_;
};

const std::string kSubject = "/subjects/s01";
const std::string kTrial = kSubject + "/trials/jump";
const std::string kKnee = kTrial + "/joints/knee";

TEST_F(ResultFileTest, WritesTheRootAttributes) {
    const std::string path = writeCommitted("out.h5");
    const H5Id file = openFile(path);
    ASSERT_TRUE(file.isValid());
    EXPECT_EQ(readStringAttribute(file.get(), "/", "format"), "jointkin-results");
    EXPECT_EQ(readIntsAttribute(file.get(), "/", "format_version_major"), std::vector<int>{1});
    EXPECT_EQ(readIntsAttribute(file.get(), "/", "format_version_minor"), std::vector<int>{3});
    EXPECT_EQ(readStringAttribute(file.get(), "/", "program"), "jointkin");
    EXPECT_EQ(readStringAttribute(file.get(), "/", "program_version"), kVersion);
    EXPECT_EQ(readStringAttribute(file.get(), "/", "angle_unit"), "deg");
    EXPECT_EQ(readStringAttribute(file.get(), "/", "length_unit"), "m");
    EXPECT_EQ(readStringAttribute(file.get(), "/", "time_unit"), "s");
    const std::string created = readStringAttribute(file.get(), "/", "created_utc");
    ASSERT_EQ(created.size(), 20u) << created;  // 2026-12-13T07:00:00Z
    EXPECT_EQ(created[10], 'T');
    EXPECT_EQ(created[19], 'Z');
}

TEST_F(ResultFileTest, WritesEveryDatasetWithItsShape) {
    const H5Id file = openFile(writeCommitted("out.h5", makePosesOptions()));
    ASSERT_TRUE(file.isValid());
    const hsize_t n = kDynamicFrames;
    EXPECT_EQ(readShape(file.get(), kTrial + "/time"), Shape{n});
    EXPECT_EQ(readShape(file.get(), kKnee + "/grood_suntay"), (Shape{n, 3}));
    EXPECT_EQ(readShape(file.get(), kKnee + "/cardan_zyx"), (Shape{n, 3}));
    EXPECT_EQ(readShape(file.get(), kKnee + "/valid"), Shape{n});
    EXPECT_EQ(readShape(file.get(), kKnee + "/flags"), Shape{n});
    for (const char* segment : {"thigh", "shank"}) {
        const std::string at = kTrial + "/segments/" + segment;
        EXPECT_EQ(readShape(file.get(), at + "/X_GcsAcs"), (Shape{n, 4, 4}));
        // The per-frame technical frame follows from X_LcsAcs; it is not stored.
        EXPECT_FALSE(hasLink(file.get(), at + "/X_GcsLcs"));
        EXPECT_EQ(readShape(file.get(), at + "/flags"), Shape{n});
        const std::string calibration = kSubject + "/calibration/" + segment;
        for (const char* pose : {"/X_LcsAcs", "/X_GcsLcs", "/X_GcsAcs"})
            EXPECT_EQ(readShape(file.get(), calibration + pose), (Shape{4, 4}));
    }
    EXPECT_EQ(readShape(file.get(), kSubject + "/calibration/landmarks"), (Shape{2, 3}));
    EXPECT_EQ(readStringsAttribute(file.get(), kSubject + "/calibration/landmarks", "names"),
              (std::vector<std::string>{"KJC", "AJC"}));
    EXPECT_EQ(readShape(file.get(), kSubject + "/static/joints/knee/grood_suntay"), (Shape{1, 3}));
    EXPECT_EQ(readShape(file.get(), kSubject + "/static/joints/knee/cardan_zyx"), (Shape{1, 3}));
}

// The same values bit for bit, NaN where NaN.
bool isSameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST_F(ResultFileTest, LeavesThePosesOutUnlessAsked) {
    const H5Id lean = openFile(writeCommitted("lean.h5"));
    const H5Id poses = openFile(writeCommitted("poses.h5", makePosesOptions()));
    ASSERT_TRUE(lean.isValid() && poses.isValid());
    for (const char* segment : {"thigh", "shank"}) {
        const std::string at = kTrial + "/segments/" + segment;
        EXPECT_FALSE(hasLink(lean.get(), at + "/X_GcsAcs")) << segment;
        EXPECT_TRUE(hasLink(lean.get(), at + "/flags")) << segment;
        EXPECT_TRUE(hasLink(poses.get(), at + "/X_GcsAcs")) << segment;
    }
    // Everything else is the same in both.
    for (const std::string& set : {kKnee + "/grood_suntay", kKnee + "/cardan_zyx"})
        EXPECT_TRUE(isSameBits(readDoubles(lean.get(), set), readDoubles(poses.get(), set))) << set;
    EXPECT_EQ(readBytes(lean.get(), kKnee + "/flags"), readBytes(poses.get(), kKnee + "/flags"));
}

TEST_F(ResultFileTest, StreamedInSmallBlocksOnTwoThreadsEqualsTheWholeTrial) {
    // 6 frames in blocks of 4 (one whole chunk, one padded) and of 1, with
    // and without compression: every dataset as writeSubject() writes it.
    const std::string whole = writeCommitted("whole.h5", makePosesOptions());
    for (const auto& [blockFrames, gzip] : {std::pair<long, int>{4, 0}, {1, 0}, {4, 3}}) {
        ResultOptions options = makePosesOptions();
        options.gzip = gzip;
        const std::string path =
            dir_ + "/blocks" + std::to_string(blockFrames) + "_" + std::to_string(gzip) + ".h5";
        {
            ResultFile out(path, model_, getModelSource(), options);
            out.beginSubject(subject_, model_, getModelSource());
            std::unique_ptr<TrialStream> stream =
                out.beginTrial(subject_.id, subject_.trials[0], blockFrames);
            streamTrialKinematics(model_, subject_.calibration, *dynamic_,
                                  StreamOptions{blockFrames, 2},
                                  [&](const KinematicsBlock& block) { stream->write(block); });
            stream.reset();
            out.finishSubject(subject_.id, subject_.staticSource.digest,
                              {subject_.trials[0].source.digest});
            out.commit();
        }
        const H5Id a = openFile(whole), b = openFile(path);
        ASSERT_TRUE(a.isValid() && b.isValid());
        for (const std::string& set :
             {kKnee + "/grood_suntay", kKnee + "/cardan_zyx", kTrial + "/segments/thigh/X_GcsAcs",
              kTrial + "/segments/shank/X_GcsAcs", kTrial + "/time"})
            EXPECT_TRUE(isSameBits(readDoubles(a.get(), set), readDoubles(b.get(), set)))
                << set << ", blocks of " << blockFrames << ", gzip " << gzip;
        for (const std::string& set :
             {kKnee + "/valid", kKnee + "/flags", kTrial + "/segments/thigh/flags"})
            EXPECT_EQ(readBytes(a.get(), set), readBytes(b.get(), set)) << set;
        EXPECT_EQ(readStringAttribute(b.get(), kSubject, "status"), "ok");
        EXPECT_EQ(readStringAttribute(b.get(), kTrial, "source_xxh3"), test::kXxh3Abc);
        EXPECT_EQ(readStringAttribute(b.get(), kSubject, "static_xxh3"), test::kXxh3Empty);
    }
}

TEST_F(ResultFileTest, CompressesWhenAskedWithTheSameValues) {
    ResultOptions gzip = makePosesOptions();
    gzip.gzip = 6;
    const H5Id plain = openFile(writeCommitted("plain.h5", makePosesOptions()));
    const H5Id packed = openFile(writeCommitted("packed.h5", gzip));
    ASSERT_TRUE(plain.isValid() && packed.isValid());
    for (const std::string& set :
         {kKnee + "/grood_suntay", kTrial + "/segments/thigh/X_GcsAcs", kTrial + "/time"})
        EXPECT_TRUE(isSameBits(readDoubles(plain.get(), set), readDoubles(packed.get(), set)))
            << set;
    EXPECT_EQ(readBytes(plain.get(), kKnee + "/valid"), readBytes(packed.get(), kKnee + "/valid"));
    // Uncompressed, a per-frame dataset is contiguous (its rows written to
    // their place with pwrite); compressed, it is chunked and deflated.
    auto layoutOf = [](hid_t file, const std::string& set) {
        const hid_t id = H5Dopen2(file, set.c_str(), H5P_DEFAULT);
        const hid_t dcpl = H5Dget_create_plist(id);
        const H5D_layout_t layout = H5Pget_layout(dcpl);
        H5Pclose(dcpl);
        H5Dclose(id);
        return layout;
    };
    for (const std::string& set : {kKnee + "/grood_suntay", kKnee + "/valid", kTrial + "/time"}) {
        EXPECT_EQ(layoutOf(plain.get(), set), H5D_CONTIGUOUS) << set;
        EXPECT_EQ(layoutOf(packed.get(), set), H5D_CHUNKED) << set;
    }
}

TEST_F(ResultFileTest, WritesTheAnglesInDegreesWithTheirConventions) {
    const H5Id file = openFile(writeCommitted("out.h5"));
    ASSERT_TRUE(file.isValid());
    const JointAngles& knee = getKinematics().joints[0];
    for (size_t k = 0; k < 2; ++k) {
        const AngleSetDef& def = model_.joints[0].angleSets[k];
        const std::string at = kKnee + "/" + def.name;
        const std::vector<double> values = readDoubles(file.get(), at);
        ASSERT_EQ(values.size(), 3u * kDynamicFrames);
        for (int f = 0; f < kDynamicFrames; ++f)
            for (int c = 0; c < 3; ++c)
                EXPECT_TRUE(isSameValue(values[3 * f + c], knee.sets[k](f, c) * kDegPerRad,
                                        kWrittenAngle_deg))
                    << at << " frame " << f << " column " << c;
        EXPECT_EQ(readStringAttribute(file.get(), at, "units"), "deg");
        EXPECT_EQ(readStringAttribute(file.get(), at, "sequence"), k == 0 ? "XYZ" : "ZYX");
        EXPECT_EQ(readStringAttribute(file.get(), at, "rotation_type"), "body-fixed");
        EXPECT_EQ(readStringsAttribute(file.get(), at, "columns"),
                  (std::vector<std::string>{"flexion", "adduction", "internal_rotation"}));
        EXPECT_EQ(readIntsAttribute(file.get(), at, "sequence_rotation"),
                  k == 0 ? (std::vector<int>{1, 2, 3}) : (std::vector<int>{3, 2, 1}));
        EXPECT_EQ(readDoublesAttribute(file.get(), at, "signs"), (std::vector<double>{-1, 1, 1}));
        EXPECT_EQ(readDoublesAttribute(file.get(), at, "offsets"), (std::vector<double>{0, 0, 0}));
        EXPECT_EQ(readStringsAttribute(file.get(), at, "positive")[0], "knee flexed");
        const std::vector<double> margin = readDoublesAttribute(file.get(), at, "gimbal_margin");
        ASSERT_EQ(margin.size(), 1u);
        EXPECT_NEAR(margin[0], 1.0, kWrittenAngle_deg);
    }
    EXPECT_EQ(readStringAttribute(file.get(), kKnee, "proximal"), "thigh");
    EXPECT_EQ(readStringAttribute(file.get(), kKnee, "distal"), "shank");
    EXPECT_EQ(readStringAttribute(file.get(), kKnee, "side"), "right");
    EXPECT_EQ(readStringsAttribute(file.get(), kKnee, "angle_sets"),
              (std::vector<std::string>{"grood_suntay", "cardan_zyx"}));

    const std::vector<double> staticAngles =
        readDoubles(file.get(), kSubject + "/static/joints/knee/grood_suntay");
    ASSERT_EQ(staticAngles.size(), 3u);
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(staticAngles[c],
                    subject_.calibration.staticAngles[0].sets[0](0, c) * kDegPerRad,
                    kWrittenAngle_deg);
}

TEST_F(ResultFileTest, MarksTheFrameWithoutAClusterMarker) {
    const H5Id file = openFile(writeCommitted("out.h5", makePosesOptions()));
    ASSERT_TRUE(file.isValid());
    const std::vector<unsigned char> valid = readBytes(file.get(), kKnee + "/valid");
    const std::vector<unsigned char> jointFlags = readBytes(file.get(), kKnee + "/flags");
    const std::vector<unsigned char> thighFlags =
        readBytes(file.get(), kTrial + "/segments/thigh/flags");
    const std::vector<unsigned char> shankFlags =
        readBytes(file.get(), kTrial + "/segments/shank/flags");
    const std::vector<double> angles = readDoubles(file.get(), kKnee + "/grood_suntay");
    const std::vector<double> thighPoses =
        readDoubles(file.get(), kTrial + "/segments/thigh/X_GcsAcs");
    ASSERT_EQ(valid.size(), static_cast<size_t>(kDynamicFrames));
    ASSERT_EQ(thighPoses.size(), 16u * kDynamicFrames);
    ASSERT_EQ(angles.size(), 3u * kDynamicFrames);
    for (int f = 0; f < kDynamicFrames; ++f) {
        const bool isGap = f == kFrameWithoutT1;
        EXPECT_EQ(valid[f], isGap ? 0 : 1) << f;
        EXPECT_EQ(thighFlags[f], isGap ? FrameMissingMarker : FrameOk) << f;
        EXPECT_EQ(shankFlags[f], FrameOk) << f;
        EXPECT_EQ(jointFlags[f], isGap ? JointProximalInvalid : JointOk) << f;
        EXPECT_EQ(std::isnan(angles[3 * f]), isGap) << f;
        EXPECT_EQ(std::isnan(thighPoses[16 * f]), isGap) << f;
    }
}

TEST_F(ResultFileTest, WritesPosesRowMajor) {
    const H5Id file = openFile(writeCommitted("out.h5", makePosesOptions()));
    ASSERT_TRUE(file.isValid());
    for (size_t s = 0; s < model_.segments.size(); ++s) {
        const std::string segment = model_.segments[s].name;
        const SegmentTrack& track = getKinematics().segments[s];
        const std::vector<double> acs =
            readDoubles(file.get(), kTrial + "/segments/" + segment + "/X_GcsAcs");
        for (size_t f = 0; f < kDynamicFrames; ++f)
            expectPose(acs, f, track.X_GcsAcs[f], segment + " X_GcsAcs frame " + std::to_string(f));
        const SegmentCalibration& c = subject_.calibration.segments[s];
        const std::string at = kSubject + "/calibration/" + segment;
        expectPose(readDoubles(file.get(), at + "/X_LcsAcs"), 0, c.X_LcsAcs, at + "/X_LcsAcs");
        expectPose(readDoubles(file.get(), at + "/X_GcsLcs"), 0, c.X_GcsLcs, at + "/X_GcsLcs");
        expectPose(readDoubles(file.get(), at + "/X_GcsAcs"), 0, c.X_GcsAcs, at + "/X_GcsAcs");
    }
    // Row-major means p sits in the last column: the thigh's technical frame
    // rebuilt from the file, X_GcsAcs * inv(X_LcsAcs), has its origin at T2.
    const std::vector<double> acs = readDoubles(file.get(), kTrial + "/segments/thigh/X_GcsAcs");
    const std::vector<double> lcsAcs =
        readDoubles(file.get(), kSubject + "/calibration/thigh/X_LcsAcs");
    ASSERT_EQ(acs.size(), 16u * kDynamicFrames);
    ASSERT_EQ(lcsAcs.size(), 16u);
    const auto makeTransform = [](const double* m) {
        const SimTK::Mat33 R(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
        return SimTK::Transform(SimTK::Rotation(R, true), SimTK::Vec3(m[3], m[7], m[11]));
    };
    const int f = 1;
    const SimTK::Transform X_GcsLcs =
        makeTransform(acs.data() + 16 * f) * ~makeTransform(lcsAcs.data());
    const SimTK::Vec3 t2 = calcThighMotion(f) * findStaticMarker_m("T2");
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(X_GcsLcs.p()[r], t2[r], kRebuiltPosition_m) << r;
}

TEST_F(ResultFileTest, WritesLandmarksTimeAndSubjectAttributes) {
    const H5Id file = openFile(writeCommitted("out.h5"));
    ASSERT_TRUE(file.isValid());
    const std::vector<double> landmarks =
        readDoubles(file.get(), kSubject + "/calibration/landmarks");
    ASSERT_EQ(landmarks.size(), 6u);
    const SimTK::Vec3 kjc = (findStaticMarker_m("LAT_KNEE") + findStaticMarker_m("MED_KNEE")) / 2;
    const SimTK::Vec3 ajc = (findStaticMarker_m("LAT_ANKLE") + findStaticMarker_m("MED_ANKLE")) / 2;
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(landmarks[c], kjc[c], test::tol::kRoundoff);
        EXPECT_NEAR(landmarks[3 + c], ajc[c], test::tol::kRoundoff);
    }
    EXPECT_EQ(readDoubles(file.get(), kTrial + "/time"), dynamic_->time_s);
    EXPECT_EQ(readStringAttribute(file.get(), kTrial + "/time", "units"), "s");
    EXPECT_EQ(readIntsAttribute(file.get(), kTrial, "frame_count"),
              std::vector<int>{kDynamicFrames});
    EXPECT_EQ(readStringAttribute(file.get(), kTrial, "source_file"), dynamicPath_);
    EXPECT_EQ(readStringAttribute(file.get(), kTrial, "source_unit"), "mm");
    EXPECT_EQ(readStringAttribute(file.get(), kSubject, "static_file"), staticPath_);
    EXPECT_EQ(readStringAttribute(file.get(), kSubject, "static_unit"), "mm");
    EXPECT_EQ(readIntsAttribute(file.get(), kSubject, "static_frames"), std::vector<int>{1});
}

TEST_F(ResultFileTest, WritesProvenance) {
    ResultOptions options;
    options.checksum = Checksum::Sha256;
    subject_.staticSource.digest = calcFileSha256(staticPath_);
    subject_.trials[0].source.digest = calcFileSha256(dynamicPath_);
    options.commandLine = "jointkin run --model knee_right.xml";
    const H5Id file = openFile(writeCommitted("out.h5", options));
    ASSERT_TRUE(file.isValid());
    EXPECT_EQ(readStringDataset(file.get(), "/provenance/model_xml"),
              test::readTextFile(modelPath_));
    EXPECT_EQ(readStringDataset(file.get(), "/provenance/setup_xml"), "");
    EXPECT_EQ(readStringAttribute(file.get(), "/provenance", "model_file"), modelPath_);
    EXPECT_EQ(readStringAttribute(file.get(), "/provenance", "model_sha256"),
              calcFileSha256(modelPath_));
    EXPECT_EQ(readStringAttribute(file.get(), "/provenance", "command_line"), options.commandLine);
    // The stand-in files hold "abc" and nothing: their digests are known.
    EXPECT_EQ(readStringAttribute(file.get(), kTrial, "source_sha256"),
              calcFileSha256(dynamicPath_));
    EXPECT_EQ(readStringAttribute(file.get(), kTrial, "source_sha256"), test::kSha256Abc);
    EXPECT_EQ(readStringAttribute(file.get(), kSubject, "static_sha256"), test::kSha256Empty);
}

TEST_F(ResultFileTest, RadiansWhenAsked) {
    ResultOptions options;
    options.angleUnit = AngleUnit::Radian;
    const H5Id file = openFile(writeCommitted("out_rad.h5", options));
    ASSERT_TRUE(file.isValid());
    EXPECT_EQ(readStringAttribute(file.get(), "/", "angle_unit"), "rad");
    const std::string at = kKnee + "/grood_suntay";
    EXPECT_EQ(readStringAttribute(file.get(), at, "units"), "rad");
    const std::vector<double> values = readDoubles(file.get(), at);
    ASSERT_EQ(values.size(), 3u * kDynamicFrames);
    const JointAngles& knee = getKinematics().joints[0];
    for (int f = 0; f < kDynamicFrames; ++f)
        for (int c = 0; c < 3; ++c)
            EXPECT_TRUE(isSameValue(values[3 * f + c], knee.sets[0](f, c), test::tol::kRoundoff))
                << f << "," << c;
    const std::vector<double> margin = readDoublesAttribute(file.get(), at, "gimbal_margin");
    ASSERT_EQ(margin.size(), 1u);
    EXPECT_NEAR(margin[0], 1 / kDegPerRad, test::tol::kRoundoff);
}

TEST_F(ResultFileTest, WithoutCommitLeavesNoFile) {
    const std::string path = dir_ + "/out.h5";
    {
        ResultFile out(path, model_, getModelSource(), {});
        out.writeSubject(subject_);
        EXPECT_EQ(findPartialFiles(dir_).size(), 1u);  // the temporary exists meanwhile
        EXPECT_FALSE(fs::exists(path));
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(findPartialFiles(dir_), std::vector<std::string>{});
}

TEST_F(ResultFileTest, CommitLeavesOnlyTheFinalFile) {
    const std::string path = writeCommitted("out.h5");
    EXPECT_TRUE(fs::exists(path));
    EXPECT_EQ(findPartialFiles(dir_), std::vector<std::string>{});
}

TEST_F(ResultFileTest, SameSubjectTwiceIsAnError) {
    const std::string path = dir_ + "/out.h5";
    {
        ResultFile out(path, model_, getModelSource(), {});
        out.writeSubject(subject_);
        try {
            out.writeSubject(subject_);
            FAIL() << "no Error";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("s01"), std::string::npos) << e.what();
        }
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(findPartialFiles(dir_), std::vector<std::string>{});
}

TEST_F(ResultFileTest, CommitOntoAFolderIsAnErrorAndLeavesNoPartial) {
    const std::string path = dir_ + "/taken.h5";
    fs::create_directories(path);
    {
        ResultFile out(path, model_, getModelSource(), {});
        out.writeSubject(subject_);
        try {
            out.commit();
            FAIL() << "no Error";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
    EXPECT_TRUE(fs::is_directory(path));
    EXPECT_EQ(findPartialFiles(dir_), std::vector<std::string>{});
}

TEST_F(ResultFileTest, MissingOutputFolderIsAnErrorNamingIt) {
    const std::string folder = dir_ + "/no_such_folder";
    try {
        ResultFile out(folder + "/out.h5", model_, getModelSource(), {});
        FAIL() << "no Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(folder), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(folder));
}

}  // namespace
}  // namespace jointkin
