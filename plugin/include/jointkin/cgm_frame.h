// The Conventional Gait Model's segment frames as technical-frame rules: each
// rebuilds its segment in every frame from the Plug-in Gait markers and the
// subject's parameters, through the chain pelvis -> hip centre (Davis) ->
// knee centre (chord) -> ankle centre (chord) -> foot (cgm.h). The
// parameters are read from the static trial (a C3D's PROCESSING group) or
// given as numbers in the model, and fixed at calibration. Metres, radians,
// Gcs. docs/cgm.md describes the model; notation: docs/notation.md.
#pragma once

#include <SimTKcommon.h>

#include <string>
#include <vector>

#include "jointkin/rules.h"

namespace jointkin {

enum class CgmSegment { Pelvis, Femur, Tibia, Foot };

/// How the foot frame is oriented (Plug-in Gait's static offsets).
enum class CgmFootOffsets {
    /// Plug-in Gait's dynamic foot: the static trial fixes two offsets, the
    /// YXZ Cardan angles q1 (plantarflexion, about Y) and q2 (rotation, about
    /// X) of the heel-toe foot in the uncorrected foot (toe to ankle centre);
    /// every frame turns the uncorrected foot by Ry(q1) Rx(q2). The third
    /// angle is dropped, as Plug-in Gait drops it.
    Static,
    /// The same with the whole rotation kept (all three angles), so the foot
    /// of the static posture is exactly the heel-toe foot.
    StaticFull,
    /// The heel-toe foot in every frame (Plug-in Gait's static processing); the
    /// heel marker is needed in every trial.
    Heel,
    /// The uncorrected foot: Z from the toe marker to the ankle centre.
    None,
};

/// One subject parameter: `source` is "GROUP:NAME", a parameter of the static
/// trial (C3D, e.g. "PROCESSING:RLegLength"), or a number; either in mm (a
/// length), degrees (an angle) or 0/1 (a flag).
struct CgmParameter {
    std::string role;    ///< model attribute, for messages ("knee_width")
    std::string source;  ///< as written in the model
};

/// Everything a CGM rule is declared with. Marker names and parameter sources
/// as in the model, with any "{S}" already replaced by R or L.
struct CgmFrameDef {
    CgmSegment segment = CgmSegment::Pelvis;
    bool right = true;
    /// Pelvis: origin at the hip-centre midpoint (else the ASIS midpoint);
    /// femur: at the hip centre (else the knee centre); tibia: at the knee
    /// centre (else the ankle centre). The foot's origin is the ankle centre.
    bool originProximal = false;
    bool applyTorsion = false;  ///< tibia: rotate about Z by the tibial torsion
    CgmFootOffsets footOffsets = CgmFootOffsets::Static;
    int verticalAxis = 2;  ///< lab axis (0 x, 1 y, 2 z) that points up, for the flat foot
    std::string rightAsis, leftAsis, rightPsis, leftPsis, sacrum;  ///< sacrum empty: PSIS midpoint
    std::string thigh, knee, tibia, ankle, toe, heel;
    CgmParameter legLengthRight{"leg_length_right", ""}, legLengthLeft{"leg_length_left", ""};
    CgmParameter interAsis{"inter_asis", ""};
    CgmParameter asisTrochanterRight{"asis_trochanter_right", ""};
    CgmParameter asisTrochanterLeft{"asis_trochanter_left", ""};
    CgmParameter markerDiameter{"marker_diameter", ""};
    CgmParameter kneeWidth{"knee_width", ""}, ankleWidth{"ankle_width", ""};
    CgmParameter tibialTorsion{"tibial_torsion", ""}, flatFoot{"flat_foot", ""};
};

/// The subject's parameters in SI units, as the static trial fixed them.
struct CgmSubject {
    double legLengthRight_m = 0, legLengthLeft_m = 0, interAsis_m = 0;
    double asisTrochanterRight_m = 0, asisTrochanterLeft_m = 0, markerDiameter_m = 0;
    double kneeWidth_m = 0, ankleWidth_m = 0, tibialTorsion_rad = 0;
    bool flatFoot = false;
};

/// A CGM segment frame (CgmPelvisFrame, CgmFemurFrame, CgmTibiaFrame,
/// CgmFootFrame in the model). Usable only after calibrate(): the parameters
/// (and the foot's offset) come from the static trial.
class CgmFrameRule final : public TechnicalFrameRule {
  public:
    explicit CgmFrameRule(CgmFrameDef def);
    const char* typeName() const override;
    const std::vector<std::string>& markerNames() const override { return markers_; }
    /// X_GcsLcs of the CGM segment in each frame; FrameMissingMarker where a
    /// marker of the chain is NaN, FrameDegenerate where a construction fails
    /// (collinear markers, a joint width larger than the marker's distance to
    /// the proximal centre).
    void calcPoses(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                   unsigned char* flags) const override;
    /// Resolves the parameters on the static trial (one frame, metres): a
    /// parameter it lacks is derived where the method says how (inter-ASIS
    /// distance from the ASIS markers, ASIS-trochanter distance from the leg
    /// length, no tibial torsion, no flat foot), else an Error naming the trial
    /// and the parameter. The foot also fixes its static offset.
    std::shared_ptr<const TechnicalFrameRule> calibrate(
        const MarkerTrial& staticTrial) const override;

    const CgmFrameDef& getDef() const { return def_; }
    /// The parameters in use; valid after calibrate().
    const CgmSubject& getSubject() const { return subject_; }
    /// The foot's static offset R_UncorrectedFoot (Static, StaticFull), fixed
    /// by calibrate(): Ry(q1) Rx(q2), or the whole rotation.
    const SimTK::Rotation& getFootOffset() const { return R_UncFoot_; }
    /// The offsets as Plug-in Gait reports them (StaticPlantFlex,
    /// StaticRotOff), radians: -q1 and q2 (right) or -q2 (left); valid after
    /// calibrate() with Static or StaticFull.
    double getStaticPlantarflexion() const { return staticPlantarflexion_rad_; }
    double getStaticRotationOffset() const { return staticRotationOffset_rad_; }

  private:
    struct Chain;
    bool calcChain(const double* const* markers, long f, Chain& chain) const;

    CgmFrameDef def_;
    std::vector<std::string> markers_;
    int sacrum_ = -1, thigh_ = -1, tibia_ = -1, toe_ = -1, heel_ = -1;  // indices into markers_
    bool calibrated_ = false;
    CgmSubject subject_;
    SimTK::Rotation R_UncFoot_;
    double staticPlantarflexion_rad_ = 0, staticRotationOffset_rad_ = 0;
};

}  // namespace jointkin
