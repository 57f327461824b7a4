// The CGM segment frames as technical-frame rules (cgm_frame.h), on the
// building blocks of cgm.h. Metres, radians, Gcs. Notation: docs/notation.md.
#include "jointkin/cgm_frame.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "jointkin/cgm.h"
#include "jointkin/error.h"
#include "jointkin/frames.h"
#include "jointkin/marker_trial.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {

// One frame of the chain, as far as the segment needs it.
struct CgmFrameRule::Chain {
    SimTK::Transform X_GcsPelvis;
    SimTK::Vec3 p_hipRight, p_hipLeft, p_knee, p_ankle;
    SimTK::Rotation R_GcsFemur, R_GcsTibia;
    unsigned char flag = FrameOk;
};

namespace {

SimTK::Vec3 getPoint(const double* const* markers, int m, long f) {
    const double* p = markers[m] + 3 * f;
    return {p[0], p[1], p[2]};
}

// The knee's tibia rotated about its long axis by the tibial torsion, positive
// external: about -Z on the right, +Z on the left (Y points left on both).
SimTK::Rotation applyTorsion(const SimTK::Rotation& R_GcsTibia, bool right, double torsion_rad) {
    return R_GcsTibia * SimTK::Rotation(right ? -torsion_rad : torsion_rad, SimTK::ZAxis);
}

}  // namespace

CgmFrameRule::CgmFrameRule(CgmFrameDef def) : def_(std::move(def)) {
    markers_ = {def_.rightAsis, def_.leftAsis};
    if (!def_.sacrum.empty()) {
        sacrum_ = 2;
        markers_.push_back(def_.sacrum);
    } else {
        markers_.push_back(def_.rightPsis);
        markers_.push_back(def_.leftPsis);
    }
    const CgmSegment s = def_.segment;
    if (s != CgmSegment::Pelvis) {
        thigh_ = static_cast<int>(markers_.size());
        markers_.push_back(def_.thigh);
        markers_.push_back(def_.knee);
    }
    if (s == CgmSegment::Tibia || s == CgmSegment::Foot) {
        tibia_ = static_cast<int>(markers_.size());
        markers_.push_back(def_.tibia);
        markers_.push_back(def_.ankle);
    }
    if (s == CgmSegment::Foot) {
        toe_ = static_cast<int>(markers_.size());
        markers_.push_back(def_.toe);
        if (def_.footOffsets == CgmFootOffsets::Heel) {
            heel_ = toe_ + 1;
            markers_.push_back(def_.heel);
        }
    }
}

const char* CgmFrameRule::typeName() const {
    switch (def_.segment) {
        case CgmSegment::Pelvis:
            return "CgmPelvisFrame";
        case CgmSegment::Femur:
            return "CgmFemurFrame";
        case CgmSegment::Tibia:
            return "CgmTibiaFrame";
        case CgmSegment::Foot:
            return "CgmFootFrame";
    }
    return "CgmFrame";
}

bool CgmFrameRule::calcChain(const double* const* markers, long f, Chain& c) const {
    const int last = static_cast<int>(markers_.size());
    for (int m = 0; m < last; ++m)
        if (!getPoint(markers, m, f).isFinite()) {
            c.flag = FrameMissingMarker;
            return false;
        }
    c.flag = FrameDegenerate;
    const SimTK::Vec3 p_sacrum = sacrum_ >= 0
                                     ? getPoint(markers, sacrum_, f)
                                     : (getPoint(markers, 2, f) + getPoint(markers, 3, f)) / 2;
    if (!calcCgmPelvisFrame(getPoint(markers, 0, f), getPoint(markers, 1, f), p_sacrum,
                            c.X_GcsPelvis))
        return false;
    const CgmSubject& s = subject_;
    const double meanLeg_m = (s.legLengthRight_m + s.legLengthLeft_m) / 2;
    c.p_hipRight =
        c.X_GcsPelvis * calcDavisHipCentreInPelvis(true, meanLeg_m, s.interAsis_m,
                                                   s.asisTrochanterRight_m, s.markerDiameter_m);
    c.p_hipLeft =
        c.X_GcsPelvis * calcDavisHipCentreInPelvis(false, meanLeg_m, s.interAsis_m,
                                                   s.asisTrochanterLeft_m, s.markerDiameter_m);
    if (thigh_ < 0) return true;

    const double radius_m = s.markerDiameter_m / 2;
    const SimTK::Vec3 p_hip = def_.right ? c.p_hipRight : c.p_hipLeft;
    const SimTK::Vec3 p_kne = getPoint(markers, thigh_ + 1, f);
    if (!calcChordPoint(getPoint(markers, thigh_, f), p_hip, p_kne, s.kneeWidth_m / 2 + radius_m,
                        c.p_knee) ||
        !calcCgmLimbRotation(def_.right, p_hip, c.p_knee, p_kne, c.R_GcsFemur))
        return false;
    if (tibia_ < 0) return true;

    const SimTK::Vec3 p_ank = getPoint(markers, tibia_ + 1, f);
    if (!calcChordPoint(getPoint(markers, tibia_, f), c.p_knee, p_ank,
                        s.ankleWidth_m / 2 + radius_m, c.p_ankle) ||
        !calcCgmLimbRotation(def_.right, c.p_knee, c.p_ankle, p_ank, c.R_GcsTibia))
        return false;
    if (def_.applyTorsion || def_.segment == CgmSegment::Foot)
        c.R_GcsTibia = applyTorsion(c.R_GcsTibia, def_.right, s.tibialTorsion_rad);
    return true;
}

void CgmFrameRule::calcPoses(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                             unsigned char* flags) const {
    if (!calibrated_)
        throw std::logic_error(std::string(typeName()) + ": calcPoses before calibrate");
    const int vertical = def_.verticalAxis;
    Chain c;
    for (long f = 0; f < n; ++f) {
        flags[f] = FrameOk;
        if (!calcChain(markers, f, c)) {
            flags[f] = c.flag;
            X_GcsLcs[f] = makeNaNTransform();
            continue;
        }
        switch (def_.segment) {
            case CgmSegment::Pelvis:
                X_GcsLcs[f] =
                    def_.originProximal
                        ? SimTK::Transform(c.X_GcsPelvis.R(), (c.p_hipRight + c.p_hipLeft) / 2)
                        : c.X_GcsPelvis;
                break;
            case CgmSegment::Femur:
                X_GcsLcs[f] = SimTK::Transform(
                    c.R_GcsFemur,
                    def_.originProximal ? (def_.right ? c.p_hipRight : c.p_hipLeft) : c.p_knee);
                break;
            case CgmSegment::Tibia:
                X_GcsLcs[f] =
                    SimTK::Transform(c.R_GcsTibia, def_.originProximal ? c.p_knee : c.p_ankle);
                break;
            case CgmSegment::Foot: {
                const SimTK::Vec3 p_toe = getPoint(markers, toe_, f);
                SimTK::Vec3 d_toeToHeel = c.p_ankle - p_toe;
                if (heel_ >= 0) {
                    d_toeToHeel = getPoint(markers, heel_, f) - p_toe;
                    if (subject_.flatFoot) d_toeToHeel[vertical] = 0;
                }
                SimTK::Rotation R_GcsFoot;
                if (!calcCgmFootRotation(d_toeToHeel, c.R_GcsTibia.y(), R_GcsFoot)) {
                    flags[f] = FrameDegenerate;
                    X_GcsLcs[f] = makeNaNTransform();
                    continue;
                }
                if (def_.footOffsets == CgmFootOffsets::Static ||
                    def_.footOffsets == CgmFootOffsets::StaticFull)
                    R_GcsFoot = R_GcsFoot * R_UncFoot_;
                X_GcsLcs[f] = SimTK::Transform(R_GcsFoot, c.p_ankle);
                break;
            }
        }
    }
}

namespace {

// Resolves one parameter on the static trial: a number as written (mm, deg,
// flag), else the trial's parameter of that name; nullopt when the trial
// lacks it.
std::optional<double> findParameterValue(const CgmParameter& p, const MarkerTrial& trial) {
    if (const std::optional<double> number = text::parseNumber(p.source)) return number;
    const std::vector<double>* values = trial.findParameter(p.source);
    if (values == nullptr || values->empty()) return std::nullopt;
    return values->front();
}

[[noreturn]] void throwMissingParameter(const CgmParameter& p, const MarkerTrial& trial) {
    throw Error(ErrorContext{trial.sourceFile, 0, p.role, -1},
                "the static trial has no parameter '" + p.source +
                    "'; give it a number in the model (mm) or add it to the trial");
}

double resolveLength(const CgmParameter& p, const MarkerTrial& trial) {
    const std::optional<double> v_mm = findParameterValue(p, trial);
    if (!v_mm) throwMissingParameter(p, trial);
    if (!(*v_mm > 0))
        throw Error(ErrorContext{trial.sourceFile, 0, p.role, -1},
                    "parameter '" + p.source + "' is " + text::formatNumber(*v_mm) +
                        " mm; a positive length is needed");
    return *v_mm / 1000;
}

SimTK::Vec3 findStaticMarker(const MarkerTrial& trial, const std::string& name,
                             const std::string& user) {
    const int m = trial.findMarker(name);
    if (m < 0)
        throw Error(ErrorContext{trial.sourceFile, 0, name, -1},
                    "static trial lacks this marker, needed by " + user);
    const SimTK::Vec3 p(trial.positions[m](0, 0), trial.positions[m](1, 0),
                        trial.positions[m](2, 0));
    if (!p.isFinite())
        throw Error(ErrorContext{trial.sourceFile, 0, name, 0},
                    "marker is missing (NaN) in the static trial, needed by " + user);
    return p;
}

}  // namespace

std::shared_ptr<const TechnicalFrameRule> CgmFrameRule::calibrate(
    const MarkerTrial& staticTrial) const {
    auto rule = std::make_shared<CgmFrameRule>(*this);
    CgmSubject& s = rule->subject_;
    s.legLengthRight_m = resolveLength(def_.legLengthRight, staticTrial);
    s.legLengthLeft_m = resolveLength(def_.legLengthLeft, staticTrial);
    s.markerDiameter_m = resolveLength(def_.markerDiameter, staticTrial);
    if (findParameterValue(def_.interAsis, staticTrial))
        s.interAsis_m = resolveLength(def_.interAsis, staticTrial);
    else
        s.interAsis_m = (findStaticMarker(staticTrial, def_.leftAsis, typeName()) -
                         findStaticMarker(staticTrial, def_.rightAsis, typeName()))
                            .norm();
    s.asisTrochanterRight_m = findParameterValue(def_.asisTrochanterRight, staticTrial)
                                  ? resolveLength(def_.asisTrochanterRight, staticTrial)
                                  : calcAsisTrochanterDistance(s.legLengthRight_m);
    s.asisTrochanterLeft_m = findParameterValue(def_.asisTrochanterLeft, staticTrial)
                                 ? resolveLength(def_.asisTrochanterLeft, staticTrial)
                                 : calcAsisTrochanterDistance(s.legLengthLeft_m);
    if (thigh_ >= 0) s.kneeWidth_m = resolveLength(def_.kneeWidth, staticTrial);
    if (tibia_ >= 0) {
        s.ankleWidth_m = resolveLength(def_.ankleWidth, staticTrial);
        s.tibialTorsion_rad =
            findParameterValue(def_.tibialTorsion, staticTrial).value_or(0) * kPi / 180;
    }
    if (toe_ >= 0) s.flatFoot = findParameterValue(def_.flatFoot, staticTrial).value_or(0) != 0;
    rule->calibrated_ = true;
    if (def_.segment != CgmSegment::Foot || (def_.footOffsets != CgmFootOffsets::Static &&
                                             def_.footOffsets != CgmFootOffsets::StaticFull))
        return rule;

    // The static offset: the heel-toe foot in the uncorrected one, both built
    // on the static posture, as YXZ Cardan angles R = Ry(q1) Rx(q2) Rz(q3):
    // q1 = atan2(r13, r33), q2 = asin(-r23) (Plug-in Gait's static
    // plantarflexion and rotation offsets); Static drops q3.
    std::vector<std::vector<double>> points;
    for (const std::string& name : markers_) {
        const SimTK::Vec3 p = findStaticMarker(staticTrial, name, typeName());
        points.push_back({p[0], p[1], p[2]});
    }
    const SimTK::Vec3 p_heel = findStaticMarker(staticTrial, def_.heel, typeName());
    std::vector<const double*> columns;
    for (const std::vector<double>& p : points) columns.push_back(p.data());
    Chain c;
    const std::string item = std::string(typeName()) + " static offset";
    if (!rule->calcChain(columns.data(), 0, c))
        throw Error(ErrorContext{staticTrial.sourceFile, 0, item, 0},
                    "the pelvis, femur or tibia cannot be built in the static posture");
    const SimTK::Vec3 p_toe = findStaticMarker(staticTrial, def_.toe, typeName());
    SimTK::Vec3 d_toeToHeel = p_heel - p_toe;
    if (s.flatFoot) d_toeToHeel[def_.verticalAxis] = 0;
    SimTK::Rotation R_GcsUnc, R_GcsFoot;
    if (!calcCgmFootRotation(c.p_ankle - p_toe, c.R_GcsTibia.y(), R_GcsUnc) ||
        !calcCgmFootRotation(d_toeToHeel, c.R_GcsTibia.y(), R_GcsFoot))
        throw Error(ErrorContext{staticTrial.sourceFile, 0, item, 0},
                    "the toe, heel and ankle centre do not make a foot in the static posture");
    const SimTK::Rotation R_UncFoot = ~R_GcsUnc * R_GcsFoot;
    const SimTK::Mat33& r = R_UncFoot.asMat33();
    const double q1 = std::atan2(r(0, 2), r(2, 2));
    const double q2 = std::asin(std::clamp(-r(1, 2), -1.0, 1.0));
    rule->R_UncFoot_ = def_.footOffsets == CgmFootOffsets::StaticFull
                           ? R_UncFoot
                           : SimTK::Rotation(q1, SimTK::YAxis) * SimTK::Rotation(q2, SimTK::XAxis);
    rule->staticPlantarflexion_rad_ = -q1;
    rule->staticRotationOffset_rad_ = def_.right ? q2 : -q2;
    return rule;
}

}  // namespace jointkin
