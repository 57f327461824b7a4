// models/cgm1_lower_body.xml on Vicon's static trial (tests/data/vicon,
// SOURCE.md) against the Plug-in Gait outputs stored in the same file: the
// model calibrates on the trial and then computes every frame of it as a
// dynamic trial. The tolerances are the differences measured when the model
// was written (docs/cgm.md), rounded up; see there for what limits each.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "jointkin/c3d_reader.h"
#include "jointkin/cgm_frame.h"
#include "jointkin/kinematics.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_io.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

const double kDeg = 180 / SimTK::Pi;

struct CgmRun {
    Model model;
    C3dFile stored;
    TrialKinematics kinematics;
    Calibration calibration;
};

const CgmRun& getRun(const std::string& modelText = "") {
    static std::map<std::string, CgmRun> runs;
    auto it = runs.find(modelText);
    if (it != runs.end()) return it->second;
    CgmRun run;
    const std::string modelPath = test::sourcePath("models/cgm1_lower_body.xml");
    run.model = modelText.empty() ? readModelFile(modelPath) : readModelText(modelText, modelPath);
    const std::string path = test::dataPath("vicon/FunctionalStatic.c3d");
    run.stored = readC3dFile(path);
    const MarkerTrial trial = readC3dTrial(path, {});
    run.calibration = calcCalibration(run.model, trial);
    run.kinematics = calcTrialKinematics(run.model, run.calibration, trial);
    return runs.emplace(modelText, std::move(run)).first->second;
}

const Eigen::Matrix3Xd& getStored(const C3dFile& file, const std::string& label) {
    const auto at = std::find(file.labels.begin(), file.labels.end(), label);
    EXPECT_NE(at, file.labels.end()) << label;
    return file.points[static_cast<std::size_t>(at - file.labels.begin())];
}

// Max |jointkin - Vicon| per angle column (deg) over every frame.
Eigen::Vector3d calcMaxAngleDifference(const CgmRun& run, const std::string& joint,
                                       const std::string& viconLabel) {
    const Eigen::Matrix3Xd& stored = getStored(run.stored, viconLabel);
    int j = 0;
    while (run.model.joints[j].name != joint) ++j;
    const JointAngles& angles = run.kinematics.joints[j];
    Eigen::Vector3d worst = Eigen::Vector3d::Zero();
    for (long f = 0; f < stored.cols(); ++f) {
        EXPECT_TRUE(angles.isValid(f)) << joint << " frame " << f;
        for (int c = 0; c < 3; ++c)
            worst[c] = std::max(worst[c], std::abs(angles.sets[0](f, c) * kDeg - stored(c, f)));
    }
    return worst;
}

// Max distance (mm) between a carried landmark and Vicon's point.
double calcMaxPointDifference(const CgmRun& run, const std::string& landmark,
                              const std::string& viconLabel) {
    const Eigen::Matrix3Xd& stored = getStored(run.stored, viconLabel);
    const int l = run.model.findLandmark(landmark);
    for (const LandmarkTrack& track : run.kinematics.landmarks) {
        if (track.landmark != l) continue;
        return ((track.p_GcsL * 1000 - stored).colwise().norm()).maxCoeff();
    }
    ADD_FAILURE() << landmark << " is not carried";
    return 0;
}

TEST(CgmTrial, JointCentresMatchVicons) {
    const CgmRun& run = getRun();
    // Hip, knee and ankle centres and the pelvis origin (PELO, between the
    // hip centres): measured at most 5.4e-5 mm, the rounding of Vicon's
    // 32-bit floats (about 3e-5 mm at 500 mm).
    for (const auto& [landmark, vicon] : std::map<std::string, std::string>{{"PELO", "PELO"},
                                                                            {"RHJC", "RFEP"},
                                                                            {"LHJC", "LFEP"},
                                                                            {"RKJC", "RFEO"},
                                                                            {"LKJC", "LFEO"},
                                                                            {"RAJC", "RTIO"},
                                                                            {"LAJC", "LTIO"}}) {
        SCOPED_TRACE(landmark);
        EXPECT_LT(calcMaxPointDifference(run, landmark, vicon), 2e-4);
    }
}

TEST(CgmTrial, HipAndKneeAnglesMatchVicons) {
    // Measured at most 1.3e-6 deg: the rounding of Vicon's floats.
    const CgmRun& run = getRun();
    for (const auto& [joint, vicon] :
         std::map<std::string, std::string>{{"hip_r", "RHipAngles"},
                                            {"hip_l", "LHipAngles"},
                                            {"knee_r", "RKneeAngles"},
                                            {"knee_l", "LKneeAngles"}}) {
        SCOPED_TRACE(joint);
        const Eigen::Vector3d worst = calcMaxAngleDifference(run, joint, vicon);
        for (int c = 0; c < 3; ++c) EXPECT_LT(worst[c], 1e-4) << "column " << c;
    }
}

// The model's text with every foot's offsets="static" replaced.
std::string makeFootVariant(const std::string& offsets) {
    std::string text = test::readTextFile(test::sourcePath("models/cgm1_lower_body.xml"));
    for (const char* side : {"right", "left"})
        text = test::replaceFirst(
            text, std::string("<CgmFootFrame side=\"") + side + "\" offsets=\"static\"/>",
            std::string("<CgmFootFrame side=\"") + side + "\" offsets=\"" + offsets + "\"/>");
    return text;
}

void expectAnkleWithin(const CgmRun& run, const Eigen::Vector3d& right,
                       const Eigen::Vector3d& left) {
    for (const auto& [joint, vicon, limit] : {std::make_tuple("ankle_r", "RAnkleAngles", right),
                                              std::make_tuple("ankle_l", "LAnkleAngles", left)}) {
        SCOPED_TRACE(joint);
        const Eigen::Vector3d worst = calcMaxAngleDifference(run, joint, vicon);
        for (int c = 0; c < 3; ++c) EXPECT_LT(worst[c], limit[c]) << "column " << c;
    }
}

TEST(CgmTrial, AnkleAnglesWithTheHeelFootMatchVicons) {
    // Plug-in Gait's static processing builds the foot from the heel in every
    // frame; offsets="heel" does the same. Measured at most 1e-6 deg.
    const Eigen::Vector3d limit(1e-4, 1e-4, 1e-4);
    expectAnkleWithin(getRun(makeFootVariant("heel")), limit, limit);
}

TEST(CgmTrial, StaticFootOffsetsMatchVicons) {
    // Vicon's StaticPlantFlex and StaticRotOff are the mean over the static
    // frames of the per-frame offsets; jointkin takes them from the mean
    // posture. Measured differences (deg): 3.2e-5 and 2.0e-5 (right), 5.4e-5
    // and 1.6e-6 (left).
    const CgmRun& run = getRun();
    for (const auto& [segment, side] :
         {std::make_pair("foot_r", "R"), std::make_pair("foot_l", "L")}) {
        SCOPED_TRACE(segment);
        const auto* rule = dynamic_cast<const CgmFrameRule*>(
            run.calibration.segments[run.model.findSegment(segment)].technical.get());
        ASSERT_NE(rule, nullptr);
        EXPECT_NEAR(rule->getStaticPlantarflexion() * kDeg,
                    run.stored.findParameter("PROCESSING", std::string(side) + "StaticPlantFlex")
                        ->numbers.at(0),
                    1e-4);
        EXPECT_NEAR(rule->getStaticRotationOffset() * kDeg,
                    run.stored.findParameter("PROCESSING", std::string(side) + "StaticRotOff")
                        ->numbers.at(0),
                    1e-4);
    }
}

TEST(CgmTrial, AnkleAnglesWithTheStaticOffsetsStayNearVicons) {
    // Plug-in Gait's dynamic foot (the model's): two offsets fixed on the mean
    // posture and the third angle dropped, against Vicon's heel-toe foot of
    // the static processing. The dropped angle shows as inversion; the heel
    // marker's motion against the toe and ankle centre, which fixed offsets
    // cannot follow, as the rest. Measured maxima (deg): right 0.221, 1.257,
    // 0.080; left 0.421, 2.281, 0.507.
    expectAnkleWithin(getRun(), Eigen::Vector3d(0.23, 1.26, 0.09),
                      Eigen::Vector3d(0.43, 2.29, 0.51));
}

TEST(CgmTrial, AnkleAnglesWithTheFullStaticOffsetStayNearVicons) {
    // offsets="static_full": the whole offset rotation kept, so only the heel
    // marker's motion over the trial remains. Measured maxima (deg): right
    // 0.146, 0.094, 0.081; left 0.140, 0.049, 0.499.
    expectAnkleWithin(getRun(makeFootVariant("static_full")), Eigen::Vector3d(0.15, 0.1, 0.09),
                      Eigen::Vector3d(0.15, 0.05, 0.5));
}

}  // namespace
}  // namespace jointkin
