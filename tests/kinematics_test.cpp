// Calibration and joint angles on synthetic trials whose knee angles are known
// by construction: random anatomies, random lab orientations, random poses.
#include "jointkin/kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "jointkin/error.h"
#include "jointkin/model_xml.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using jointkin::test::kNaN;
using test::tol::kExactAngle_rad;
const double kDeg = SimTK::Pi / 180;
/// Positions are rebuilt from products of a few rotations of unit size
/// applied to lengths under 2 m: rounding stays far below a nanometre.
constexpr double kExactLength_m = 1e-12;

Model loadKneeModel() {
    return readModelFile(test::sourcePath("models/knee_right.xml"));
}

// A right leg built so that knee_right.xml's anatomical frames are known
// exactly: in the thigh Acs, the epicondyles lie at (+-w, 0, +-e) (midpoint at
// the origin, lateral on +x) and the ASIS on +z; the shank Acs shares the
// origin, its z points from the ankle centre (on its -z axis) to the origin.
// The static knee rotation R0 = R_u(a0) R_y(b0), u the epicondylar axis, keeps
// the epicondylar line in the shank's x-z plane too, as the model requires.
class SyntheticLeg {
  public:
    explicit SyntheticLeg(std::mt19937_64& rng) : rng_(rng) {
        std::uniform_real_distribution<double> width(0.040, 0.060), tilt(-0.010, 0.010),
            thigh(0.35, 0.45), shank(0.33, 0.43), flex(-20 * kDeg, 20 * kDeg),
            add(-5 * kDeg, 5 * kDeg);
        w_ = width(rng);
        e_ = tilt(rng);
        thighLength_ = thigh(rng);
        shankLength_ = shank(rng);
        const SimTK::UnitVec3 u(SimTK::Vec3(w_, 0, e_));
        R0_ = SimTK::Rotation(flex(rng), u) * SimTK::Rotation(add(rng), SimTK::YAxis);
        X_GcsThigh0_ = makeRandomPose();
        for (int k = 0; k < 3; ++k) {
            thighCluster_.push_back(makeClusterPoint(0.15 + 0.05 * k));
            shankCluster_.push_back(makeClusterPoint(-0.10 - 0.06 * k));
        }
    }

    SimTK::Transform makeRandomPose() {
        std::uniform_real_distribution<double> p(-2.0, 2.0);
        return SimTK::Transform(test::makeRandomRotation(rng_),
                                SimTK::Vec3(p(rng_), p(rng_), p(rng_)));
    }

    const SimTK::Rotation& getStaticKneeRotation() const { return R0_; }
    SimTK::Transform calcStaticShankPose() const { return X_GcsThigh0_ * SimTK::Transform(R0_); }
    const SimTK::Transform& getStaticThighPose() const { return X_GcsThigh0_; }

    MarkerTrial makeStaticTrial() const {
        MarkerTrial t = makeEmptyTrial("static.synthetic", 1);
        const SimTK::Transform& X_T = X_GcsThigh0_;
        const SimTK::Transform X_S = calcStaticShankPose();
        const SimTK::Vec3 ajc = X_S * SimTK::Vec3(0, 0, -shankLength_);
        const SimTK::Vec3 malleolus = X_S.R() * SimTK::Vec3(0.035, 0.012, 0.004);
        addPoint(t, "ASIS", {X_T * SimTK::Vec3(0, 0, thighLength_)});
        addPoint(t, "LAT_KNEE", {X_T * SimTK::Vec3(w_, 0, e_)});
        addPoint(t, "MED_KNEE", {X_T * SimTK::Vec3(-w_, 0, -e_)});
        addPoint(t, "LAT_ANKLE", {ajc + malleolus});
        addPoint(t, "MED_ANKLE", {ajc - malleolus});
        addClusters(t, {X_T}, {X_S});
        return t;
    }

    /// Markers of a dynamic trial with thigh Acs poses X_GcsThigh and knee
    /// transforms X_ThighShank (shank Acs in thigh Acs).
    MarkerTrial makeDynamicTrial(const std::vector<SimTK::Transform>& X_GcsThigh,
                                 const std::vector<SimTK::Transform>& X_ThighShank) const {
        MarkerTrial t = makeEmptyTrial("dynamic.synthetic", static_cast<long>(X_GcsThigh.size()));
        std::vector<SimTK::Transform> X_GcsShank;
        for (size_t f = 0; f < X_GcsThigh.size(); ++f)
            X_GcsShank.push_back(X_GcsThigh[f] * X_ThighShank[f]);
        addClusters(t, X_GcsThigh, X_GcsShank);
        return t;
    }

  private:
    // A cluster marker in an Acs: on the front-lateral surface, at height z.
    SimTK::Vec3 makeClusterPoint(double z) {
        std::uniform_real_distribution<double> x(0.02, 0.09), y(-0.05, 0.05);
        return {x(rng_), y(rng_), z};
    }

    static MarkerTrial makeEmptyTrial(const std::string& name, long frames) {
        MarkerTrial t;
        t.sourceFile = name;
        for (long f = 0; f < frames; ++f) t.time_s.push_back(0.01 * static_cast<double>(f));
        return t;
    }

    static void addPoint(MarkerTrial& t, const std::string& name,
                         const std::vector<SimTK::Vec3>& p) {
        Eigen::Matrix3Xd m(3, static_cast<long>(p.size()));
        for (size_t f = 0; f < p.size(); ++f)
            m.col(static_cast<long>(f)) << p[f][0], p[f][1], p[f][2];
        t.addMarker(name, m);
    }

    void addClusters(MarkerTrial& t, const std::vector<SimTK::Transform>& X_T,
                     const std::vector<SimTK::Transform>& X_S) const {
        const char* thighNames[] = {"T1", "T2", "T3"};
        const char* shankNames[] = {"S1", "S2", "S3"};
        for (int k = 0; k < 3; ++k) {
            std::vector<SimTK::Vec3> pt, ps;
            for (size_t f = 0; f < X_T.size(); ++f) {
                pt.push_back(X_T[f] * thighCluster_[k]);
                ps.push_back(X_S[f] * shankCluster_[k]);
            }
            addPoint(t, thighNames[k], pt);
            addPoint(t, shankNames[k], ps);
        }
    }

    std::mt19937_64& rng_;
    double w_, e_, thighLength_, shankLength_;
    SimTK::Rotation R0_;
    SimTK::Transform X_GcsThigh0_;
    std::vector<SimTK::Vec3> thighCluster_, shankCluster_;
};

// Clinical angles of knee_right.xml from a known knee rotation, via Simbody's
// conversion (an independent reference): grood_suntay = body XYZ (a, b, c) ->
// (-a, b, c); cardan_zyx = body ZYX (psi, theta, phi) -> (-phi, theta, psi).
SimTK::Vec3 calcExpectedGroodSuntay(const SimTK::Rotation& R) {
    const SimTK::Vec3 q = R.convertThreeAxesRotationToThreeAngles(
        SimTK::BodyRotationSequence, SimTK::XAxis, SimTK::YAxis, SimTK::ZAxis);
    return {-q[0], q[1], q[2]};
}

SimTK::Vec3 calcExpectedCardanZyx(const SimTK::Rotation& R) {
    const SimTK::Vec3 q = R.convertThreeAxesRotationToThreeAngles(
        SimTK::BodyRotationSequence, SimTK::ZAxis, SimTK::YAxis, SimTK::XAxis);
    return {-q[2], q[1], q[0]};
}

struct Motion {
    std::vector<SimTK::Transform> X_GcsThigh, X_ThighShank;
};

// Random thigh poses anywhere in the lab and random clinical knee angles.
Motion makeRandomMotion(SyntheticLeg& leg, std::mt19937_64& rng, int frames) {
    std::uniform_real_distribution<double> flexion(-10 * kDeg, 120 * kDeg),
        adduction(-15 * kDeg, 15 * kDeg), rotation(-30 * kDeg, 30 * kDeg), shift(-0.01, 0.01);
    Motion m;
    for (int f = 0; f < frames; ++f) {
        m.X_GcsThigh.push_back(leg.makeRandomPose());
        const SimTK::Rotation R = SimTK::Rotation(-flexion(rng), SimTK::XAxis) *
                                  SimTK::Rotation(adduction(rng), SimTK::YAxis) *
                                  SimTK::Rotation(rotation(rng), SimTK::ZAxis);
        m.X_ThighShank.emplace_back(R, SimTK::Vec3(shift(rng), shift(rng), shift(rng)));
    }
    return m;
}

void expectAnglesNear(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& got, long f,
                      const SimTK::Vec3& expected, const char* what) {
    for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(got(f, c), expected[c], kExactAngle_rad)
            << what << " frame " << f << " column " << c;
}

TEST(Kinematics, RecoversGeneratingAnglesAcrossAnatomiesAndLabOrientations) {
    const Model model = loadKneeModel();
    std::mt19937_64 rng(42);
    for (int anatomy = 0; anatomy < 25; ++anatomy) {
        SyntheticLeg leg(rng);
        const Calibration calibration = calcCalibration(model, leg.makeStaticTrial());
        // The static posture's own angles are those of R0.
        const JointAngles& s = calibration.staticAngles[0];
        expectAnglesNear(s.sets[0], 0, calcExpectedGroodSuntay(leg.getStaticKneeRotation()),
                         "static grood_suntay");
        expectAnglesNear(s.sets[1], 0, calcExpectedCardanZyx(leg.getStaticKneeRotation()),
                         "static cardan_zyx");

        const Motion motion = makeRandomMotion(leg, rng, 200);
        const TrialKinematics k = calcTrialKinematics(
            model, calibration, leg.makeDynamicTrial(motion.X_GcsThigh, motion.X_ThighShank));
        const JointAngles& knee = k.joints[0];
        for (long f = 0; f < 200; ++f) {
            ASSERT_EQ(knee.flags[f], JointOk);
            const SimTK::Rotation& R = motion.X_ThighShank[f].R();
            expectAnglesNear(knee.sets[0], f, calcExpectedGroodSuntay(R), "grood_suntay");
            expectAnglesNear(knee.sets[1], f, calcExpectedCardanZyx(R), "cardan_zyx");
            // The thigh's anatomical frame is the generating pose itself.
            const SimTK::Transform& X = k.segments[0].X_GcsAcs[f];
            ASSERT_TRUE(test::rotationsNear(X.R(), motion.X_GcsThigh[f].R(), kExactAngle_rad));
            ASSERT_LT((X.p() - motion.X_GcsThigh[f].p()).norm(), kExactLength_m);
        }
    }
}

TEST(Kinematics, ClinicalSignsFollowTheModel) {
    // A pure flexion of 30 degrees: grood_suntay flexion +30, others 0.
    const Model model = loadKneeModel();
    std::mt19937_64 rng(1);
    SyntheticLeg leg(rng);
    const Calibration calibration = calcCalibration(model, leg.makeStaticTrial());
    const SimTK::Transform X_T = leg.makeRandomPose();
    const std::vector<SimTK::Transform> knee = {
        SimTK::Transform(SimTK::Rotation(-30 * kDeg, SimTK::XAxis)),
        SimTK::Transform(SimTK::Rotation(5 * kDeg, SimTK::YAxis)),
        SimTK::Transform(SimTK::Rotation(10 * kDeg, SimTK::ZAxis))};
    const TrialKinematics k =
        calcTrialKinematics(model, calibration, leg.makeDynamicTrial({X_T, X_T, X_T}, knee));
    const auto& gs = k.joints[0].sets[0];
    EXPECT_NEAR(gs(0, 0), 30 * kDeg, kExactAngle_rad);  // flexion positive
    EXPECT_NEAR(gs(1, 1), 5 * kDeg, kExactAngle_rad);   // adduction (varus) positive
    EXPECT_NEAR(gs(2, 2), 10 * kDeg, kExactAngle_rad);  // internal rotation positive
    EXPECT_NEAR(gs(0, 1), 0, kExactAngle_rad);
    EXPECT_NEAR(gs(0, 2), 0, kExactAngle_rad);
}

TEST(Kinematics, NaNSamplesAndCollinearClustersFlagOnlyTheirFrames) {
    const Model model = loadKneeModel();
    std::mt19937_64 rng(8);
    SyntheticLeg leg(rng);
    const Calibration calibration = calcCalibration(model, leg.makeStaticTrial());
    const Motion motion = makeRandomMotion(leg, rng, 50);
    const MarkerTrial clean = leg.makeDynamicTrial(motion.X_GcsThigh, motion.X_ThighShank);
    MarkerTrial dirty = clean;
    dirty.positions[dirty.findMarker("T1")].col(10).setConstant(kNaN);
    dirty.positions[dirty.findMarker("S3")](1, 20) = kNaN;  // one coordinate is enough
    // Frame 30: S3 on the line through S2 and S1.
    const Eigen::Vector3d s1 = dirty.positions[dirty.findMarker("S1")].col(30);
    const Eigen::Vector3d s2 = dirty.positions[dirty.findMarker("S2")].col(30);
    dirty.positions[dirty.findMarker("S3")].col(30) = s2 + 2.5 * (s1 - s2);

    const TrialKinematics a = calcTrialKinematics(model, calibration, clean);
    const TrialKinematics b = calcTrialKinematics(model, calibration, dirty);
    const JointAngles& knee = b.joints[0];
    EXPECT_EQ(b.segments[0].flags[10], FrameMissingMarker);
    EXPECT_EQ(knee.flags[10], JointProximalInvalid);
    EXPECT_EQ(b.segments[1].flags[20], FrameMissingMarker);
    EXPECT_EQ(knee.flags[20], JointDistalInvalid);
    EXPECT_EQ(b.segments[1].flags[30], FrameDegenerate);
    EXPECT_EQ(knee.flags[30], JointDistalInvalid);
    for (long f = 0; f < 50; ++f) {
        const bool bad = f == 10 || f == 20 || f == 30;
        EXPECT_EQ(knee.isValid(f), !bad) << f;
        for (size_t set = 0; set < 2; ++set)
            for (int c = 0; c < 3; ++c) {
                if (bad)
                    EXPECT_TRUE(std::isnan(knee.sets[set](f, c))) << f;
                else
                    EXPECT_EQ(knee.sets[set](f, c), a.joints[0].sets[set](f, c)) << f;  // untouched
            }
    }
    EXPECT_TRUE(std::isnan(b.segments[0].X_GcsAcs[10].p()[0]));
}

TEST(Kinematics, AMissingDynamicMarkerNamesTheFileAndMarker) {
    const Model model = loadKneeModel();
    std::mt19937_64 rng(2);
    SyntheticLeg leg(rng);
    const Calibration calibration = calcCalibration(model, leg.makeStaticTrial());
    const Motion motion = makeRandomMotion(leg, rng, 3);
    MarkerTrial trial = leg.makeDynamicTrial(motion.X_GcsThigh, motion.X_ThighShank);
    const int s3 = trial.findMarker("S3");
    trial.labels.erase(trial.labels.begin() + s3);
    trial.positions.erase(trial.positions.begin() + s3);
    try {
        calcTrialKinematics(model, calibration, trial);
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("dynamic.synthetic"), std::string::npos) << what;
        EXPECT_NE(what.find("'S3'"), std::string::npos) << what;
        EXPECT_NE(what.find("segment 'shank'"), std::string::npos) << what;
        EXPECT_NE(what.find("knee_right.xml:"), std::string::npos) << what;
    }
}

TEST(Kinematics, StaticTrialProblemsStopCalibrationWithTheirName) {
    const Model model = loadKneeModel();
    std::mt19937_64 rng(3);
    SyntheticLeg leg(rng);
    MarkerTrial nanLandmark = leg.makeStaticTrial();
    nanLandmark.positions[nanLandmark.findMarker("LAT_KNEE")].setConstant(kNaN);
    EXPECT_THROW(
        {
            try {
                calcCalibration(model, nanLandmark);
            } catch (const Error& e) {
                EXPECT_NE(std::string(e.what()).find("LAT_KNEE"), std::string::npos) << e.what();
                EXPECT_NE(std::string(e.what()).find("static.synthetic"), std::string::npos);
                throw;
            }
        },
        Error);

    MarkerTrial collinear = leg.makeStaticTrial();
    const Eigen::Vector3d t1 = collinear.positions[collinear.findMarker("T1")].col(0);
    const Eigen::Vector3d t2 = collinear.positions[collinear.findMarker("T2")].col(0);
    collinear.positions[collinear.findMarker("T3")].col(0) = t2 - 0.5 * (t1 - t2);
    try {
        calcCalibration(model, collinear);
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("segment 'thigh'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
    }

    MarkerTrial lacking = leg.makeStaticTrial();
    const int asis = lacking.findMarker("ASIS");
    lacking.labels.erase(lacking.labels.begin() + asis);
    lacking.positions.erase(lacking.positions.begin() + asis);
    try {
        calcCalibration(model, lacking);
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'ASIS'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("anatomical frame of segment 'thigh'"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Kinematics, MultiFrameStaticTrialIsTheNaNAwareMean) {
    const Model model = loadKneeModel();
    std::mt19937_64 rng(4);
    SyntheticLeg leg(rng);
    const MarkerTrial one = leg.makeStaticTrial();
    // Five frames: +-d around the true positions (mean exact) and one frame
    // where T1 is missing; T1's mean then comes from the four others.
    MarkerTrial many = one;
    many.time_s = {0, 0.01, 0.02, 0.03, 0.04};
    const double d[5] = {0.001, -0.001, 0.0005, -0.0005, 0.3};
    for (size_t m = 0; m < many.positions.size(); ++m) {
        Eigen::Matrix3Xd p(3, 5);
        for (int f = 0; f < 5; ++f)
            p.col(f) = one.positions[m].col(0).array() + (f == 4 ? 0.0 : d[f]);
        many.positions[m] = p;
    }
    many.positions[many.findMarker("T1")].col(4).setConstant(kNaN);
    const MarkerTrial mean = calcStaticMean(many);
    ASSERT_EQ(mean.frameCount(), 1);
    for (int m = 0; m < one.markerCount(); ++m)
        EXPECT_LT((mean.positions[m].col(0) - one.positions[m].col(0)).norm(), kExactLength_m)
            << one.labels[m];

    MarkerTrial allMissing = many;
    allMissing.positions[0].setConstant(kNaN);
    EXPECT_TRUE(calcStaticMean(allMissing).positions[0].array().isNaN().all());

    const Calibration a = calcCalibration(model, one), b = calcCalibration(model, many);
    for (size_t s = 0; s < a.segments.size(); ++s)
        EXPECT_TRUE(
            test::rotationsNear(a.segments[s].X_LcsAcs.R(), b.segments[s].X_LcsAcs.R(), 1e-12));
}

// What the calibration says when a model's marker is absent or missing: the
// nearest labels (not all of them), and for a multi-frame static trial that it
// was averaged (not "frame 0" of a file with many frames).
std::string calcCalibrationError(const Model& model, const MarkerTrial& trial) {
    try {
        calcCalibration(model, trial);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected an Error";
    return "";
}

MarkerTrial renameMarker(MarkerTrial trial, const std::string& from, const std::string& to) {
    trial.labels[trial.findMarker(from)] = to;
    return trial;
}

MarkerTrial removeMarker(MarkerTrial trial, const std::string& name) {
    const int m = trial.findMarker(name);
    trial.labels.erase(trial.labels.begin() + m);
    trial.positions.erase(trial.positions.begin() + m);
    return trial;
}

TEST(KinematicsMessages, AMisspelledMarkerSuggestsTheNearestLabelsNotTheWholeList) {
    const Model model = loadKneeModel();
    std::mt19937_64 rng(5);
    SyntheticLeg leg(rng);
    MarkerTrial trial = renameMarker(leg.makeStaticTrial(), "LAT_KNEE", "lat_kne");
    for (int k = 0; k < 40; ++k)  // a full-body file's many other labels
        trial.addMarker("EXTRA" + std::to_string(k), trial.positions[0]);
    const std::string what = calcCalibrationError(model, trial);
    EXPECT_NE(what.find("marker 'LAT_KNEE' used by"), std::string::npos) << what;
    // 1 edit ignoring case; LAT_ANKLE is 3 away, more than the 2 allowed.
    EXPECT_NE(what.find("nearest labels in the trial: lat_kne\n"), std::string::npos) << what;
    EXPECT_EQ(what.find("EXTRA7"), std::string::npos) << what;
    EXPECT_NE(what.find("the trial has 51 marker labels"), std::string::npos) << what;

    const std::string far =
        calcCalibrationError(model, renameMarker(leg.makeStaticTrial(), "ASIS", "PELVIS_FRONT"));
    EXPECT_NE(far.find("'ASIS' used by"), std::string::npos) << far;
    EXPECT_NE(far.find("no label of the trial is near it"), std::string::npos) << far;

    // A short name: one edit only (C7 is 2 from T1, a different name, not a typo).
    const Eigen::Matrix3Xd origin = Eigen::Matrix3Xd::Zero(3, 1);
    const std::string shortName = calcCalibrationError(
        model, test::makeMarkerTrial({"C7", "T10", "XT1"}, {origin, origin, origin}));
    EXPECT_NE(shortName.find("technical frame of segment 'thigh'"), std::string::npos);
    const size_t t1 = shortName.find("marker 'T1' used by");
    ASSERT_NE(t1, std::string::npos) << shortName;
    EXPECT_EQ(shortName.substr(shortName.find(';', t1),
                               shortName.find('\n', t1) - shortName.find(';', t1)),
              "; nearest labels in the trial: T10 XT1")
        << shortName;
}

TEST(KinematicsMessages, AModelOutputPointIsNamedAsSuchNotAsAMissingMarker) {
    const Model model = loadKneeModel();
    std::mt19937_64 rng(6);
    SyntheticLeg leg(rng);
    // As the C3D reader leaves an angle out of the markers.
    MarkerTrial trial = removeMarker(leg.makeStaticTrial(), "LAT_KNEE");
    trial.nonMarkerPoints.push_back({"LAT_KNEE", "POINT:ANGLES"});
    const std::string what = calcCalibrationError(model, trial);
    EXPECT_NE(what.find("'LAT_KNEE' used by"), std::string::npos) << what;
    EXPECT_NE(what.find("the file holds it as a POINT:ANGLES point, not a marker"),
              std::string::npos)
        << what;
}

TEST(KinematicsMessages, AMarkerMissingInAnAveragedStaticTrialSaysItWasAveraged) {
    const Model model = loadKneeModel();
    std::mt19937_64 rng(7);
    SyntheticLeg leg(rng);
    const MarkerTrial one = leg.makeStaticTrial();
    MarkerTrial many = one;
    many.time_s = {0, 0.01, 0.02, 0.03};
    for (Eigen::Matrix3Xd& p : many.positions) p = p.replicate(1, 4).eval();
    many.positions[many.findMarker("LAT_KNEE")].setConstant(kNaN);
    const std::string averaged = calcCalibrationError(model, many);
    EXPECT_EQ(averaged.rfind("static.synthetic: LAT_KNEE: marker is missing (NaN) in all 4 frames "
                             "of the static trial, which are averaged into its one posture",
                             0),
              0u)
        << averaged;
    EXPECT_EQ(averaged.find("(frame"), std::string::npos) << averaged;

    MarkerTrial single = one;  // one frame: that frame is the place to look
    single.positions[single.findMarker("LAT_KNEE")].setConstant(kNaN);
    const std::string once = calcCalibrationError(model, single);
    EXPECT_NE(once.find("is missing (NaN) in the static trial"), std::string::npos) << once;
    EXPECT_NE(once.find("(frame 0)"), std::string::npos) << once;

    MarkerTrial cluster = many;  // a technical frame that cannot be built
    cluster.positions[cluster.findMarker("LAT_KNEE")] =
        one.positions[one.findMarker("LAT_KNEE")].replicate(1, 4).eval();
    cluster.positions[cluster.findMarker("T1")].setConstant(kNaN);
    const std::string frame = calcCalibrationError(model, cluster);
    EXPECT_NE(frame.find("segment 'thigh': cannot build the technical frame in the static trial "
                         "(the mean of its 4 frames)"),
              std::string::npos)
        << frame;
    EXPECT_EQ(frame.find("(frame"), std::string::npos) << frame;
}

}  // namespace
}  // namespace jointkin
