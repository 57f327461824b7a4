// The CGM frame rules (cgm_frame.h) on a leg made by construction from known
// angles: the rule must give back the frames the markers were placed from.
#include "jointkin/cgm_frame.h"

#include <gtest/gtest.h>

#include <cmath>

#include "jointkin/frames.h"
#include "jointkin/marker_trial.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using test::rotationsNear;

const double kDeg = SimTK::Pi / 180;

// A right leg built from known angles: pelvis pose, hip centre by the method's
// numbers, femur and tibia rotations from Plug-in Gait angles, then the
// markers placed where the method expects them.
struct SyntheticLeg {
    MarkerTrial trial;
    SimTK::Transform X_GcsPelvis;
    SimTK::Rotation R_GcsFemur, R_GcsTibia, R_GcsFoot;
    SimTK::Rotation R_GcsHeelFoot;  ///< the heel-toe foot: R_GcsFoot Ry(-12 deg) Rx(3 deg)
    SimTK::Vec3 hip, knee, ankle;
};

SimTK::Rotation rotationYxz(double a, double b, double c) {
    return SimTK::Rotation(a, SimTK::YAxis) * SimTK::Rotation(b, SimTK::XAxis) *
           SimTK::Rotation(c, SimTK::ZAxis);
}

SyntheticLeg makeRightLeg() {
    SyntheticLeg leg;
    leg.X_GcsPelvis =
        SimTK::Transform(SimTK::Rotation(0.3, SimTK::ZAxis), SimTK::Vec3(0.5, 0.4, 0.9));
    // Leg lengths 0.9 m, inter-ASIS 0.25 m, ASIS-trochanter 0.065 m, markers 14 mm:
    // C = 0.0882, d = 0.072 (cgm.h).
    const double c = 0.0882, d = 0.072;
    leg.hip =
        leg.X_GcsPelvis * SimTK::Vec3(c * std::cos(0.5) * std::sin(0.314) - d * std::cos(0.314),
                                      -(0.125 - c * std::sin(0.5)),
                                      -c * std::cos(0.5) * std::cos(0.314) - d * std::sin(0.314));
    // Hip flexion 30, adduction 5, internal rotation 10 deg (flexion = -q1).
    leg.R_GcsFemur = leg.X_GcsPelvis.R() * rotationYxz(-30 * kDeg, 5 * kDeg, 10 * kDeg);
    leg.knee = leg.hip - leg.R_GcsFemur * SimTK::Vec3(0, 0, 0.4);
    // Knee flexion 40, varus 3, internal rotation -5 deg.
    leg.R_GcsTibia = leg.R_GcsFemur * rotationYxz(40 * kDeg, 3 * kDeg, -5 * kDeg);
    leg.ankle = leg.knee - leg.R_GcsTibia * SimTK::Vec3(0, 0, 0.38);
    // The uncorrected foot: 10 deg about the tibia's Y from the 90 deg offset.
    leg.R_GcsFoot = leg.R_GcsTibia * SimTK::Rotation(-100 * kDeg, SimTK::YAxis);
    leg.R_GcsHeelFoot = leg.R_GcsFoot * SimTK::Rotation(-12 * kDeg, SimTK::YAxis) *
                        SimTK::Rotation(3 * kDeg, SimTK::XAxis);
    const double knee_offset = 0.1 / 2 + 0.007, ankle_offset = 0.07 / 2 + 0.007;
    const SimTK::Vec3 kne = leg.knee + leg.R_GcsFemur * SimTK::Vec3(0, -knee_offset, 0);
    const SimTK::Vec3 ank = leg.ankle + leg.R_GcsTibia * SimTK::Vec3(0, -ankle_offset, 0);
    std::vector<std::pair<std::string, SimTK::Vec3>> points = {
        {"RASI", leg.X_GcsPelvis * SimTK::Vec3(0, -0.125, 0)},
        {"LASI", leg.X_GcsPelvis * SimTK::Vec3(0, 0.125, 0)},
        {"RPSI", leg.X_GcsPelvis * SimTK::Vec3(-0.16, -0.04, 0)},
        {"LPSI", leg.X_GcsPelvis * SimTK::Vec3(-0.16, 0.04, 0)},
        {"RTHI", leg.knee + leg.R_GcsFemur * SimTK::Vec3(0, -0.08, 0.2)},
        {"RKNE", kne},
        {"RTIB", leg.ankle + leg.R_GcsTibia * SimTK::Vec3(0, -0.07, 0.15)},
        {"RANK", ank},
        {"RTOE", leg.ankle - leg.R_GcsFoot * SimTK::Vec3(0, 0, 0.14)},
    };
    const SimTK::Vec3 toe = points.back().second;
    points.push_back({"RHEE", toe + leg.R_GcsHeelFoot * SimTK::Vec3(0, 0, 0.2)});
    std::vector<std::string> labels;
    std::vector<Eigen::Matrix3Xd> positions;
    for (const auto& [name, p] : points) {
        labels.push_back(name);
        positions.emplace_back(Eigen::Matrix3Xd(3, 1));
        positions.back().col(0) << p[0], p[1], p[2];
    }
    leg.trial = test::makeMarkerTrial(labels, positions);
    leg.trial.parameters = {
        {"PROCESSING:RLegLength", {900}},        {"PROCESSING:LLegLength", {900}},
        {"PROCESSING:InterAsisDistance", {250}}, {"PROCESSING:Marker Diameter", {14}},
        {"PROCESSING:RKneeWidth", {100}},        {"PROCESSING:RAnkleWidth", {70}}};
    return leg;
}

CgmFrameDef makeRightDef(CgmSegment segment) {
    CgmFrameDef d;
    d.segment = segment;
    d.right = true;
    d.rightAsis = "RASI", d.leftAsis = "LASI", d.rightPsis = "RPSI", d.leftPsis = "LPSI";
    d.thigh = "RTHI", d.knee = "RKNE", d.tibia = "RTIB", d.ankle = "RANK", d.toe = "RTOE";
    d.heel = "RHEE";
    d.footOffsets = CgmFootOffsets::None;
    d.legLengthRight.source = "PROCESSING:RLegLength";
    d.legLengthLeft.source = "PROCESSING:LLegLength";
    d.interAsis.source = "PROCESSING:InterAsisDistance";
    d.asisTrochanterRight.source = "65";                                // a number in the model, mm
    d.asisTrochanterLeft.source = "PROCESSING:LAsisTrocanterDistance";  // absent: derived
    d.markerDiameter.source = "PROCESSING:Marker Diameter";
    d.kneeWidth.source = "PROCESSING:RKneeWidth";
    d.ankleWidth.source = "PROCESSING:RAnkleWidth";
    d.tibialTorsion.source = "PROCESSING:RTibialTorsion";  // absent: 0
    return d;
}

SimTK::Transform calcPose(const CgmFrameRule& rule, const MarkerTrial& trial) {
    const auto calibrated = rule.calibrate(trial);
    std::vector<const double*> columns;
    for (const std::string& name : calibrated->markerNames())
        columns.push_back(trial.positions[trial.findMarker(name)].data());
    SimTK::Transform X;
    unsigned char flag = 0;
    calibrated->calcPoses(columns.data(), 1, &X, &flag);
    EXPECT_EQ(flag, FrameOk);
    return X;
}

TEST(CgmFrameRules, RebuildAConstructedLeg) {
    const SyntheticLeg leg = makeRightLeg();
    CgmFrameDef def = makeRightDef(CgmSegment::Femur);
    def.originProximal = true;
    SimTK::Transform X = calcPose(CgmFrameRule(def), leg.trial);
    EXPECT_TRUE(rotationsNear(X.R(), leg.R_GcsFemur, 1e-12));
    EXPECT_LT((X.p() - leg.hip).norm(), 1e-12);

    def.originProximal = false;
    EXPECT_LT((calcPose(CgmFrameRule(def), leg.trial).p() - leg.knee).norm(), 1e-12);

    def.segment = CgmSegment::Tibia;
    X = calcPose(CgmFrameRule(def), leg.trial);
    EXPECT_TRUE(rotationsNear(X.R(), leg.R_GcsTibia, 1e-12));
    EXPECT_LT((X.p() - leg.ankle).norm(), 1e-12);

    def.segment = CgmSegment::Foot;
    X = calcPose(CgmFrameRule(def), leg.trial);
    EXPECT_TRUE(rotationsNear(X.R(), leg.R_GcsFoot, 1e-12));

    def.segment = CgmSegment::Pelvis;
    def.originProximal = false;
    X = calcPose(CgmFrameRule(def), leg.trial);
    EXPECT_TRUE(rotationsNear(X.R(), leg.X_GcsPelvis.R(), 1e-12));
}

TEST(CgmFrameRules, FootOffsetsFromTheStaticHeel) {
    const SyntheticLeg leg = makeRightLeg();
    CgmFrameDef def = makeRightDef(CgmSegment::Foot);
    for (CgmFootOffsets offsets :
         {CgmFootOffsets::Static, CgmFootOffsets::StaticFull, CgmFootOffsets::Heel}) {
        def.footOffsets = offsets;
        const SimTK::Transform X = calcPose(CgmFrameRule(def), leg.trial);
        EXPECT_TRUE(rotationsNear(X.R(), leg.R_GcsHeelFoot, 1e-12));
        EXPECT_LT((X.p() - leg.ankle).norm(), 1e-12);
    }
    def.footOffsets = CgmFootOffsets::Static;
    const auto calibrated =
        std::dynamic_pointer_cast<const CgmFrameRule>(CgmFrameRule(def).calibrate(leg.trial));
    ASSERT_TRUE(calibrated);
    EXPECT_NEAR(calibrated->getStaticPlantarflexion(), 12 * kDeg, 1e-12);
    EXPECT_NEAR(calibrated->getStaticRotationOffset(), 3 * kDeg, 1e-12);
}

TEST(CgmFrameRules, ParametersFromTheTrialTheModelOrTheMethod) {
    SyntheticLeg leg = makeRightLeg();
    leg.trial.parameters.erase("PROCESSING:InterAsisDistance");
    const auto calibrated = std::dynamic_pointer_cast<const CgmFrameRule>(
        CgmFrameRule(makeRightDef(CgmSegment::Tibia)).calibrate(leg.trial));
    ASSERT_TRUE(calibrated);
    const CgmSubject& s = calibrated->getSubject();
    EXPECT_EQ(s.legLengthRight_m, 0.9);         // PROCESSING:RLegLength, mm
    EXPECT_EQ(s.asisTrochanterRight_m, 0.065);  // "65" in the model
    EXPECT_NEAR(s.asisTrochanterLeft_m, 0.1288 * 0.9 - 0.04856, 1e-15);  // Davis et al.
    EXPECT_NEAR(s.interAsis_m, 0.25, 1e-15);  // the ASIS markers' distance
    EXPECT_EQ(s.tibialTorsion_rad, 0.0);      // absent: none
    EXPECT_EQ(s.markerDiameter_m, 0.014);
}

TEST(CgmFrameRules, SacrumReplacesThePsisMidpoint) {
    SyntheticLeg leg = makeRightLeg();
    const Eigen::Vector3d sacrum = (leg.trial.positions[leg.trial.findMarker("RPSI")] +
                                    leg.trial.positions[leg.trial.findMarker("LPSI")]) /
                                   2;
    leg.trial.addMarker("SACR", sacrum);
    CgmFrameDef def = makeRightDef(CgmSegment::Femur);
    def.sacrum = "SACR";
    const CgmFrameRule rule(def);
    EXPECT_EQ(rule.markerNames(),
              (std::vector<std::string>{"RASI", "LASI", "SACR", "RTHI", "RKNE"}));
    EXPECT_TRUE(rotationsNear(calcPose(rule, leg.trial).R(), leg.R_GcsFemur, 1e-12));
}

TEST(CgmFrameRules, TorsionTurnsTheTibiaExternally) {
    SyntheticLeg leg = makeRightLeg();
    leg.trial.parameters["PROCESSING:RTibialTorsion"] = {20};
    CgmFrameDef def = makeRightDef(CgmSegment::Tibia);
    def.applyTorsion = true;
    const SimTK::Transform X = calcPose(CgmFrameRule(def), leg.trial);
    // External on the right: anterior X turns towards the right (-Y).
    EXPECT_TRUE(
        rotationsNear(X.R(), leg.R_GcsTibia * SimTK::Rotation(-20 * kDeg, SimTK::ZAxis), 1e-12));
}

TEST(CgmFrameRules, MissingParameterNamesTheTrialAndTheRole) {
    SyntheticLeg leg = makeRightLeg();
    leg.trial.parameters.erase("PROCESSING:RKneeWidth");
    const CgmFrameRule rule(makeRightDef(CgmSegment::Femur));
    test::expectError([&] { rule.calibrate(leg.trial); },
                      {"hand.csv", "knee_width", "PROCESSING:RKneeWidth"});
}

TEST(CgmFrameRules, MissingMarkerFlagsTheFrame) {
    SyntheticLeg leg = makeRightLeg();
    const CgmFrameRule rule(makeRightDef(CgmSegment::Tibia));
    const auto calibrated = rule.calibrate(leg.trial);
    leg.trial.positions[leg.trial.findMarker("RPSI")].col(0).setConstant(test::kNaN);
    std::vector<const double*> columns;
    for (const std::string& name : calibrated->markerNames())
        columns.push_back(leg.trial.positions[leg.trial.findMarker(name)].data());
    SimTK::Transform X;
    unsigned char flag = 0;
    calibrated->calcPoses(columns.data(), 1, &X, &flag);
    EXPECT_EQ(flag, FrameMissingMarker);
    EXPECT_TRUE(std::isnan(X.p()[0]));
}

}  // namespace
}  // namespace jointkin
