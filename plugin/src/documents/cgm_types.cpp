// The Conventional Gait Model's frame rules as document types (cgm_frame.h):
// CgmPelvisFrame, CgmFemurFrame, CgmTibiaFrame and CgmFootFrame. Marker
// names and parameter sources default to Plug-in Gait's; "{S}" in a value
// stands for R or L by the rule's side. docs/cgm.md describes the model.
#include <memory>
#include <string>

#include "documents/builtin_types.h"
#include "jointkin/cgm_frame.h"
#include "jointkin/document.h"

namespace jointkin {
namespace {

const char* const kParameterDoc =
    " (\"GROUP:NAME\": a parameter of the static trial, e.g. its C3D PROCESSING group; or a "
    "number)";

std::string withSide(std::string text, bool right) {
    for (std::size_t at; (at = text.find("{S}")) != std::string::npos;)
        text.replace(at, 3, right ? "R" : "L");
    for (std::size_t at; (at = text.find("{Side}")) != std::string::npos;)
        text.replace(at, 6, right ? "Right" : "Left");
    return text;
}

// The attributes every CGM rule reads: the pelvis markers and the hip
// parameters, since each rule rebuilds the chain from the pelvis.
void addPelvisProperties(TypeBuilder& t) {
    t.label("asis_right", "right ASIS marker").byDefault("RASI");
    t.label("asis_left", "left ASIS marker").byDefault("LASI");
    t.label("psis_right", "right PSIS marker (unused with sacrum)").byDefault("RPSI");
    t.label("psis_left", "left PSIS marker (unused with sacrum)").byDefault("LPSI");
    t.label("sacrum", "sacral marker used instead of the PSIS midpoint").optional();
    t.text("leg_length_right", std::string("right leg length, mm") + kParameterDoc)
        .byDefault("PROCESSING:RLegLength");
    t.text("leg_length_left", std::string("left leg length, mm") + kParameterDoc)
        .byDefault("PROCESSING:LLegLength");
    t.text("inter_asis",
           std::string("inter-ASIS distance, mm; when the trial lacks it, the distance between "
                       "the ASIS markers in the static trial") +
               kParameterDoc)
        .byDefault("PROCESSING:InterAsisDistance");
    t.text("asis_trochanter_right",
           std::string("right ASIS-trochanter distance, mm; when the trial lacks it, 0.1288 "
                       "leg length - 48.56 mm") +
               kParameterDoc)
        .byDefault("PROCESSING:RAsisTrocanterDistance");
    t.text(
         "asis_trochanter_left",
         std::string("left ASIS-trochanter distance, mm; derived as the right one") + kParameterDoc)
        .byDefault("PROCESSING:LAsisTrocanterDistance");
    t.text("marker_diameter", std::string("marker diameter, mm") + kParameterDoc)
        .byDefault("PROCESSING:Marker Diameter");
}

void addThighProperties(TypeBuilder& t) {
    t.choice("side", {"right", "left"}, "which leg");
    t.label("thigh", "thigh wand marker ({S}: R or L)").byDefault("{S}THI");
    t.label("knee", "lateral knee marker").byDefault("{S}KNE");
    t.text("knee_width", std::string("knee width, mm") + kParameterDoc)
        .byDefault("PROCESSING:{S}KneeWidth");
}

void addShankProperties(TypeBuilder& t) {
    t.label("tibia", "tibia wand marker").byDefault("{S}TIB");
    t.label("ankle", "lateral malleolus marker").byDefault("{S}ANK");
    t.text("ankle_width", std::string("ankle width, mm") + kParameterDoc)
        .byDefault("PROCESSING:{S}AnkleWidth");
    t.text("tibial_torsion",
           std::string("tibial torsion, deg, positive external; 0 when the trial lacks it") +
               kParameterDoc)
        .byDefault("PROCESSING:{S}TibialTorsion");
}

CgmFrameDef readCommon(const Element& e, CgmSegment segment) {
    CgmFrameDef d;
    d.segment = segment;
    d.right = segment == CgmSegment::Pelvis || e.getText("side") == "right";
    auto text = [&](const char* property) { return withSide(e.getText(property), d.right); };
    auto parameter = [&](CgmParameter& p) { p.source = text(p.role.c_str()); };
    d.rightAsis = text("asis_right");
    d.leftAsis = text("asis_left");
    d.rightPsis = text("psis_right");
    d.leftPsis = text("psis_left");
    if (e.isGiven("sacrum")) d.sacrum = text("sacrum");
    for (CgmParameter* p : {&d.legLengthRight, &d.legLengthLeft, &d.interAsis,
                            &d.asisTrochanterRight, &d.asisTrochanterLeft, &d.markerDiameter})
        parameter(*p);
    if (segment == CgmSegment::Pelvis) return d;
    d.thigh = text("thigh");
    d.knee = text("knee");
    parameter(d.kneeWidth);
    if (segment == CgmSegment::Femur) return d;
    d.tibia = text("tibia");
    d.ankle = text("ankle");
    parameter(d.ankleWidth);
    parameter(d.tibialTorsion);
    return d;
}

std::shared_ptr<const TechnicalFrameRule> makePelvis(const Element& e) {
    CgmFrameDef d = readCommon(e, CgmSegment::Pelvis);
    d.originProximal = e.getText("origin") == "hip_midpoint";
    return std::make_shared<CgmFrameRule>(d);
}

std::shared_ptr<const TechnicalFrameRule> makeFemur(const Element& e) {
    CgmFrameDef d = readCommon(e, CgmSegment::Femur);
    d.originProximal = e.getText("origin") == "hip";
    return std::make_shared<CgmFrameRule>(d);
}

std::shared_ptr<const TechnicalFrameRule> makeTibia(const Element& e) {
    CgmFrameDef d = readCommon(e, CgmSegment::Tibia);
    d.originProximal = e.getText("origin") == "knee";
    d.applyTorsion = e.getText("torsion") == "applied";
    return std::make_shared<CgmFrameRule>(d);
}

std::shared_ptr<const TechnicalFrameRule> makeFoot(const Element& e) {
    CgmFrameDef d = readCommon(e, CgmSegment::Foot);
    d.toe = withSide(e.getText("toe"), d.right);
    d.heel = withSide(e.getText("heel"), d.right);
    const std::string& offsets = e.getText("offsets");
    d.footOffsets = offsets == "static"        ? CgmFootOffsets::Static
                    : offsets == "static_full" ? CgmFootOffsets::StaticFull
                    : offsets == "heel"        ? CgmFootOffsets::Heel
                                               : CgmFootOffsets::None;
    d.flatFoot.source = withSide(e.getText("flat_foot"), d.right);
    d.verticalAxis = e.getText("vertical")[0] - 'x';
    return std::make_shared<CgmFrameRule>(d);
}

}  // namespace

void registerCgmTypes(Registry& r) {
    TypeBuilder pelvis("CgmPelvisFrame", "TechnicalFrameRule");
    pelvis.doc(
        "The Conventional Gait Model's pelvis (Davis et al. 1991): Y from the right to the "
        "left ASIS, X anterior in the plane of the ASIS and the PSIS midpoint (or sacrum), Z "
        "up. It reads the hip parameters to place the origin at the hip-centre midpoint.");
    addPelvisProperties(pelvis);
    pelvis
        .choice("origin", {"asis_midpoint", "hip_midpoint"},
                "origin at the ASIS midpoint or between the Davis hip centres")
        .byDefault("asis_midpoint")
        .frameRule(makePelvis);
    r.add(pelvis);

    TypeBuilder femur("CgmFemurFrame", "TechnicalFrameRule");
    femur.doc(
        "The Conventional Gait Model's femur: the Davis hip centre in the pelvis, the knee "
        "centre by the chord function (thigh wand, hip centre, lateral knee marker, half the "
        "knee width plus the marker radius); Z from the knee to the hip centre, Y to the left "
        "through the knee marker, X anterior.");
    addPelvisProperties(femur);
    addThighProperties(femur);
    femur.choice("origin", {"hip", "knee"}, "origin at the hip or the knee centre")
        .byDefault("hip")
        .frameRule(makeFemur);
    r.add(femur);

    TypeBuilder tibia("CgmTibiaFrame", "TechnicalFrameRule");
    tibia.doc(
        "The Conventional Gait Model's tibia: the ankle centre by the chord function (tibia "
        "wand, knee centre, lateral malleolus, half the ankle width plus the marker radius); Z "
        "from the ankle to the knee centre, Y to the left through the ankle marker, X "
        "anterior. torsion=\"applied\" turns it about Z by the tibial torsion (the ankle's "
        "torsioned tibia).");
    addPelvisProperties(tibia);
    addThighProperties(tibia);
    addShankProperties(tibia);
    tibia.choice("origin", {"knee", "ankle"}, "origin at the knee or the ankle centre")
        .byDefault("knee")
        .choice("torsion", {"none", "applied"},
                "none: the knee's tibia; applied: rotated by the tibial torsion (the ankle's)")
        .byDefault("none")
        .frameRule(makeTibia);
    r.add(tibia);

    TypeBuilder foot("CgmFootFrame", "TechnicalFrameRule");
    foot.doc(
        "The Conventional Gait Model's foot at the ankle centre: Z from the toe marker to the "
        "ankle centre, Y the torsioned tibia's Y orthogonalised, X = Y x Z (upward), then "
        "turned by the static offsets towards the heel-toe foot of the static trial (Z "
        "from toe to heel, levelled when flat_foot).");
    addPelvisProperties(foot);
    addThighProperties(foot);
    addShankProperties(foot);
    foot.label("toe", "toe marker (second metatarsal head)")
        .byDefault("{S}TOE")
        .label("heel", "heel marker (static trial; every trial with offsets=\"heel\")")
        .byDefault("{S}HEE")
        .choice("offsets", {"static", "static_full", "heel", "none"},
                "static: Plug-in Gait's dynamic foot, turned by the static plantarflexion "
                "and rotation offsets (YXZ angles of the heel-toe foot in the uncorrected one "
                "on the static trial, the third dropped); static_full: the whole rotation "
                "kept; heel: the heel-toe foot in every frame (Plug-in Gait's static "
                "processing); none: the uncorrected foot")
        .byDefault("static")
        .text("flat_foot",
              std::string("1: the sole is level in the static trial (heel at the toe's "
                          "height); 0 when the trial lacks it ({Side}: Right or Left)") +
                  kParameterDoc)
        .byDefault("PROCESSING:{Side} Foot Flat")
        .choice("vertical", {"x", "y", "z"}, "the lab axis that points up, for flat_foot")
        .byDefault("z")
        .frameRule(makeFoot);
    r.add(foot);
}

}  // namespace jointkin
