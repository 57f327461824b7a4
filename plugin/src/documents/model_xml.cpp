// Model documents: the built-in model types of the registry, and building the
// plain model types from a validated document. The structure (known elements
// and attributes, kinds of values, required ones) is checked by document.cpp;
// this file checks meaning: references between items, unique names, complete
// angle sets. Every shipped model in models/ is an example.
#include "jointkin/model_xml.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "documents/builtin_types.h"
#include "jointkin/document.h"
#include "jointkin/error.h"
#include "jointkin/least_squares_frame.h"

namespace jointkin {
namespace {

const double kDegToRad = SimTK::Pi / 180;

PropertyInfo makeName(const std::string& doc) {
    return {"name", ValueKind::Name, "", true, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeLabel(const std::string& name, const std::string& doc) {
    return {name, ValueKind::Label, "", true, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeNumber(const std::string& name, const std::string& unit, const std::string& def,
                        double lo, double hi, const std::string& doc) {
    return {name, ValueKind::Number, unit, def.empty(), def, {}, lo, hi, doc};
}
PropertyInfo makeChoice(const std::string& name, std::vector<std::string> choices,
                        const std::string& def, const std::string& doc) {
    return {name, ValueKind::Choice, "", def.empty(), def, std::move(choices), -1e300, 1e300, doc};
}

PropertyInfo makeOptionalLabel(const std::string& name, const std::string& doc) {
    return {name, ValueKind::Label, "", false, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeLabels(const std::string& name, const std::string& doc) {
    return {name, ValueKind::Labels, "", true, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeText(const std::string& name, const std::string& unit, const std::string& doc) {
    return {name, ValueKind::Text, unit, true, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeCarrier() {
    return {"segment",
            ValueKind::Name,
            "",
            false,
            "",
            {},
            -1e300,
            1e300,
            "segment whose cluster carries the landmark into every dynamic frame (optional)"};
}

/// Space-separated finite numbers; nullopt if any item is not one.
std::optional<std::vector<double>> parseNumbers(const std::string& text) {
    std::istringstream in(text);
    std::vector<double> values;
    for (std::string item; in >> item;) {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(item.c_str(), &end);
        if (end == item.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
            return std::nullopt;
        values.push_back(v);
    }
    return values;
}

std::vector<std::string> makeSequenceNames() {
    return {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"};
}

std::shared_ptr<const TechnicalFrameRule> makeThreeMarkerRule(const Element& e) {
    return std::make_shared<ThreeMarkerFrameRule>(e.getText("origin"), e.getText("axis"),
                                                  e.getText("plane"),
                                                  e.getNumber("min_angle_deg") * kDegToRad);
}

std::shared_ptr<const TechnicalFrameRule> makeClusterFitRule(const Element& e) {
    const std::vector<std::string> markers = e.getLabels("markers");
    if (markers.size() < 3)
        throw Error(e.at("markers"), "a ClusterFitFrame needs at least three markers, found " +
                                         std::to_string(markers.size()));
    for (const char* role : {"origin", "axis", "plane"})
        if (std::find(markers.begin(), markers.end(), e.getText(role)) == markers.end())
            throw Error(e.at(role), std::string(role) + " '" + e.getText(role) +
                                        "' is not one of the cluster's markers");
    const std::string &origin = e.getText("origin"), &axis = e.getText("axis"),
                      &plane = e.getText("plane");
    if (origin == axis || origin == plane || axis == plane)
        throw Error(e.at(), "origin, axis and plane must be three different markers");
    const long minMarkers = e.getInteger("min_markers");
    if (minMarkers > static_cast<long>(markers.size()))
        throw Error(e.at("min_markers"), "min_markers " + std::to_string(minMarkers) +
                                             " exceeds the cluster's " +
                                             std::to_string(markers.size()) + " markers");
    return std::make_shared<ClusterFitFrameRule>(markers, origin, axis, plane,
                                                 static_cast<int>(minMarkers),
                                                 e.getNumber("min_angle_deg") * kDegToRad);
}

std::shared_ptr<const AngleConvention> makeSequenceConvention(const Element& e) {
    const std::optional<RotationSequence> s =
        RotationSequence::parse(e.getText("sequence"), e.getText("rotation_type"));
    if (!s)
        throw Error(e.at("sequence"),
                    "not one of the twelve sequences");  // the choice list prevents it
    return std::make_shared<SequenceConvention>(*s);
}

}  // namespace

void registerModelTypes(Registry& r) {
    r.add(makeTypeInfo("JointkinModel", "Document",
                       "A model: landmarks, segments with technical and anatomical frames, joints "
                       "with their angle "
                       "conventions. Lengths in metres, angles in degrees in the document.",
                       {makeName("model name"),
                        {"format_version",
                         ValueKind::Integer,
                         "",
                         false,
                         "1",
                         {},
                         1,
                         1,
                         "model format version (1)"}},
                       {{"Description", 0, 1, "free text"},
                        {"Landmarks", 0, 1, "points derived from static-trial markers"},
                        {"Segment", 1, -1, "a rigid segment"},
                        {"Joint", 1, -1, "a joint between two segments"}}));
    r.add(makeTypeInfo("Description", "Documentation", "Free text describing the enclosing item.",
                       {}, {}, true));
    r.add(makeTypeInfo("Landmarks", "Landmarks",
                       "Points of the static trial derived from markers, evaluated in order.", {},
                       {{"<Landmark>", 0, -1, "a landmark"}}));
    r.add(makeTypeInfo(
        "Midpoint", "Landmark", "The mean of two or more points (markers or landmarks above it).",
        {makeName("landmark name, usable wherever a marker name is"),
         makeLabels("points", "markers or earlier landmarks, space separated"), makeCarrier()},
        {}));
    r.add(makeTypeInfo(
        "WeightedPoint", "Landmark",
        "A weighted combination sum_i w_i p_i of two or more points; the weights sum to 1, so the "
        "point does not depend on where the lab's origin is.",
        {makeName("landmark name, usable wherever a marker name is"),
         makeLabels("points", "markers or earlier landmarks, space separated"),
         makeText("weights", "", "one weight per point, space separated, summing to 1"),
         makeCarrier()},
        {}));
    r.add(makeTypeInfo(
        "OffsetPoint", "Landmark",
        "A point at a fixed offset from another point (or from a frame's origin) along the axes of "
        "a segment's technical or anatomical frame in the static trial; the segment carries it.",
        {makeName("landmark name, usable wherever a marker name is"),
         {"segment",
          ValueKind::Name,
          "",
          true,
          "",
          {},
          -1e300,
          1e300,
          "segment whose frame holds the offset; it carries the point into every dynamic frame"},
         makeChoice("frame", {"technical", "anatomical"}, "technical",
                    "the segment frame the offset is expressed in (static posture)"),
         makeOptionalLabel("from",
                           "marker or earlier landmark the offset starts from (default: the "
                           "frame's origin)"),
         makeText("offset_m", "m", "offset 'x y z' along the frame's axes, metres")},
        {}));
    r.add(makeTypeInfo(
        "HipJointCentre", "Landmark",
        "The hip joint centre by a regression on pelvic width (inter-ASIS distance) and depth "
        "(ASIS midpoint to PSIS midpoint) in the ISB pelvis frame (Wu et al. 2002).",
        {makeName("landmark name, usable wherever a marker name is"),
         makeChoice("method", {"bell", "harrington"}, "",
                    "bell: Bell et al. 1990 (width only); harrington: Harrington et al. 2007"),
         makeChoice("side", {"right", "left"}, "", "which hip"),
         makeLabel("asis_right", "right anterior superior iliac spine (marker or landmark)"),
         makeLabel("asis_left", "left anterior superior iliac spine (marker or landmark)"),
         makeLabel("psis_right", "right posterior superior iliac spine (marker or landmark)"),
         makeLabel("psis_left", "left posterior superior iliac spine (marker or landmark)"),
         makeCarrier()},
        {}));
    r.add(makeTypeInfo(
        "Segment", "Segment",
        "A rigid segment: a technical frame from its cluster and an anatomical frame.",
        {makeName("segment name")},
        {{"TechnicalFrame", 1, 1, "the cluster frame (Lcs)"},
         {"AnatomicalFrame", 1, 1, "the anatomical frame (Acs), calibrated on the static trial"}}));
    r.add(makeTypeInfo("TechnicalFrame", "Frame",
                       "The technical frame (Lcs), rebuilt from markers in every frame.", {},
                       {{"<TechnicalFrameRule>", 1, 1, "how the frame is built"}}));
    TypeInfo three = makeTypeInfo(
        "ThreeMarkerFrame", "TechnicalFrameRule",
        "The source document's rule: origin at the origin marker; x = unit(axis - origin); "
        "y = unit((plane - origin) x x); z = unit(x x y).",
        {makeLabel("origin", "origin marker"), makeLabel("axis", "marker the x axis points to"),
         makeLabel("plane", "marker fixing the x-z plane (on the +z side)"),
         makeNumber("min_angle_deg", "deg", "1", 0.001, 89.999,
                    "frames whose markers are within this angle of a line are flagged degenerate")},
        {});
    three.makeFrameRule = makeThreeMarkerRule;
    r.add(std::move(three));
    TypeInfo fit = makeTypeInfo(
        "ClusterFitFrame", "TechnicalFrameRule",
        "A least-squares rigid fit of a cluster of three or more markers (Soderkvist & Wedin "
        "1993). The Lcs is the ThreeMarkerFrame of origin, axis and plane in the static trial; "
        "each frame fits the static shape to the markers present.",
        {makeLabels("markers", "cluster markers, three or more, space separated"),
         makeLabel("origin", "one of markers: origin of the Lcs (as ThreeMarkerFrame)"),
         makeLabel("axis", "one of markers: the Lcs x axis points to it in the static trial"),
         makeLabel("plane", "one of markers: fixes the Lcs x-z plane in the static trial"),
         {"min_markers",
          ValueKind::Integer,
          "",
          false,
          "3",
          {},
          3,
          1000,
          "frames with fewer markers present are flagged missing"},
         makeNumber("min_angle_deg", "deg", "1", 0.001, 89.999,
                    "frames whose present markers are within about this angle of a line are "
                    "flagged degenerate")},
        {});
    fit.makeFrameRule = makeClusterFitRule;
    r.add(std::move(fit));
    r.add(makeTypeInfo("AnatomicalFrame", "Frame",
                       "The anatomical frame (Acs) in the static trial: origin at a point, the "
                       "primary axis exactly along "
                       "its direction, the secondary orthogonalised against it, the third "
                       "completing a right-handed set.",
                       {makeLabel("origin", "marker or landmark")},
                       {{"<PrimaryAxis>", 1, 1, "kept exactly (PrimaryAxis or PrimaryCrossAxis)"},
                        {"<SecondaryAxis>", 1, 1,
                         "orthogonalised against the primary (SecondaryAxis or "
                         "SecondaryCrossAxis)"}}));
    for (const char* role : {"Primary", "Secondary"}) {
        const std::string axis = std::string(role) + "Axis";
        r.add(makeTypeInfo(
            axis, axis, "A frame axis along the direction from one point to another.",
            {makeChoice("axis", {"x", "y", "z"}, "", "which axis of the frame"),
             makeLabel("from", "marker or landmark"), makeLabel("to", "marker or landmark")},
            {}));
        r.add(makeTypeInfo(
            std::string(role) + "CrossAxis", axis,
            "A frame axis along the cross product (first_to - first_from) x (second_to - "
            "second_from), formed before the axis takes its role (primary: kept exactly; "
            "secondary: orthogonalised against the primary).",
            {makeChoice("axis", {"x", "y", "z"}, "", "which axis of the frame"),
             makeLabel("first_from", "marker or landmark: start of the first direction"),
             makeLabel("first_to", "marker or landmark: end of the first direction"),
             makeLabel("second_from", "marker or landmark: start of the second direction"),
             makeLabel("second_to", "marker or landmark: end of the second direction")},
            {}));
    }
    r.add(makeTypeInfo(
        "Joint", "Joint", "The distal segment's anatomical frame in the proximal one's, as angles.",
        {makeName("joint name"),
         {"proximal", ValueKind::Name, "", true, "", {}, -1e300, 1e300, "proximal segment"},
         {"distal", ValueKind::Name, "", true, "", {}, -1e300, 1e300, "distal segment"},
         makeChoice("side", {"right", "left", "none"}, "",
                    "body side (left models mirror right ones)")},
        {{"<AngleConvention>", 1, kMaxAngleSetsPerJoint, "angle sets, one dataset each"}}));
    TypeInfo set = makeTypeInfo(
        "AngleSet", "AngleConvention",
        "An Euler/Cardan sequence of the joint rotation with a clinical name, sign and offset per "
        "angle.",
        {makeName("dataset name"),
         makeChoice("sequence", makeSequenceNames(), "", "rotation axes, first to last"),
         makeChoice("rotation_type", {"body-fixed", "space-fixed"}, "body-fixed",
                    "body-fixed: R = R1 R2 R3 about moving axes; space-fixed: R = R3 R2 R1"),
         makeNumber("gimbal_margin_deg", "deg", "1", 0, 44.999,
                    "frames this close to gimbal lock are flagged"),
         makeChoice("continuous", {"true", "false"}, "false",
                    "true: each frame takes the equivalent angles nearest the previous frame "
                    "(no wrap at +-180 deg)")},
        {{"Angle", 3, 3, "one per rotation, in output column order"}});
    set.makeAngleConvention = makeSequenceConvention;
    r.add(std::move(set));
    r.add(makeTypeInfo(
        "Angle", "Angle", "One clinical angle: clinical = sign * raw + offset.",
        {{"rotation", ValueKind::Integer, "", true, "", {}, 1, 3, "which raw angle (1, 2 or 3)"},
         {"axis",
          ValueKind::Choice,
          "",
          false,
          "",
          {"x", "y", "z"},
          -1e300,
          1e300,
          "the rotation's axis, checked against the sequence (optional)"},
         makeName("clinical name, e.g. flexion"),
         makeChoice("sign", {"1", "-1"}, "", "clinical sign"),
         makeNumber("offset_deg", "deg", "0", -360, 360, "added after the sign"),
         {"positive",
          ValueKind::Text,
          "",
          false,
          "",
          {},
          -1e300,
          1e300,
          "what a positive value means"}},
        {}));
}

namespace {

class ModelBuilder {
  public:
    ModelBuilder(Model& model, ErrorCollector& errors) : model_(model), errors_(errors) {}

    void build(const Element& root) {
        model_.name = root.getText("name");
        if (const Element* d = root.findChild("Description")) model_.description = d->getBody();
        if (const Element* landmarks = root.findChild("Landmarks"))
            for (const Element* l : landmarks->findChildren("<Landmark>")) buildLandmark(*l);
        for (const Element* s : root.findChildren("Segment")) buildSegment(*s);
        resolveLandmarkSegments();
        for (const Element* j : root.findChildren("Joint")) buildJoint(*j);
    }

  private:
    void buildLandmark(const Element& e) {
        LandmarkDef l;
        l.name = e.getText("name");
        l.where = {e.getFile(), e.getLine()};
        const std::string& type = e.getType();
        const char* pointsAttribute = "points";
        if (type == "Midpoint" || type == "WeightedPoint") {
            l.kind =
                type == "Midpoint" ? LandmarkDef::Kind::Midpoint : LandmarkDef::Kind::WeightedPoint;
            l.points = e.getLabels("points");
            if (l.points.size() < 2)
                errors_.add(e.at("points"), "landmark '" + l.name + "' needs at least two points");
            if (l.kind == LandmarkDef::Kind::WeightedPoint) buildWeights(e, l);
        } else if (type == "OffsetPoint") {
            l.kind = LandmarkDef::Kind::OffsetPoint;
            pointsAttribute = "from";
            if (e.isGiven("from")) l.points = {e.getText("from")};
            l.frame = e.getText("frame") == "anatomical" ? LandmarkDef::Frame::Anatomical
                                                         : LandmarkDef::Frame::Technical;
            const std::optional<std::vector<double>> offset = parseNumbers(e.getText("offset_m"));
            if (!offset || offset->size() != 3)
                errors_.add(e.at("offset_m"), "'" + e.getText("offset_m") +
                                                  "' is not three numbers 'x y z' (metres)");
            else
                l.offset_m = SimTK::Vec3((*offset)[0], (*offset)[1], (*offset)[2]);
        } else if (type == "HipJointCentre") {
            l.kind = LandmarkDef::Kind::HipJointCentre;
            for (const char* p : {"asis_right", "asis_left", "psis_right", "psis_left"})
                l.points.push_back(e.getText(p));
            for (size_t i = 0; i < 4; ++i)
                for (size_t k = i + 1; k < 4; ++k)
                    if (l.points[i] == l.points[k] && !l.points[i].empty())
                        errors_.add(e.at(), "landmark '" + l.name + "' uses point '" + l.points[i] +
                                                "' for two pelvis landmarks");
            l.method =
                e.getText("method") == "bell" ? HipRegression::Bell : HipRegression::Harrington;
            l.side = e.getText("side") == "left" ? Side::Left : Side::Right;
        } else {
            // A Landmark type without a builder (an extension's): reported, not guessed.
            errors_.add(e.at(), "landmark type '" + type + "' cannot be built by this version");
        }
        static const char* const kPelvisAttributes[4] = {"asis_right", "asis_left", "psis_right",
                                                         "psis_left"};
        for (size_t k = 0; k < l.points.size(); ++k) {
            const std::string& p = l.points[k];
            const char* attribute = l.kind == LandmarkDef::Kind::HipJointCentre
                                        ? kPelvisAttributes[k]
                                        : pointsAttribute;
            if (p == l.name)
                errors_.add(e.at(attribute), "landmark '" + l.name + "' refers to itself");
            else if (declaredLater(p))
                errors_.add(e.at(attribute), "landmark '" + l.name + "' uses landmark '" + p +
                                                 "', which is declared below it");
        }
        if (!pointNames_.insert(l.name).second)
            errors_.add(e.at("name"), "landmark '" + l.name + "' is declared twice");
        model_.landmarks.push_back(std::move(l));
        landmarkElements_.push_back(&e);
    }

    void buildWeights(const Element& e, LandmarkDef& l) {
        const std::optional<std::vector<double>> weights = parseNumbers(e.getText("weights"));
        if (!weights) {
            errors_.add(e.at("weights"), "'" + e.getText("weights") + "' is not a list of numbers");
            return;
        }
        l.weights = *weights;
        if (l.weights.size() != l.points.size()) {
            errors_.add(e.at("weights"), std::to_string(l.weights.size()) + " weights for " +
                                             std::to_string(l.points.size()) + " points");
            return;
        }
        double sum = 0;
        for (double w : l.weights) sum += w;
        if (std::abs(sum - 1) > 1e-9) {
            std::ostringstream text;
            text << "the weights sum to " << sum
                 << ", not 1 (otherwise the point depends on the lab's origin)";
            errors_.add(e.at("weights"), text.str());
        }
    }

    // Whether `name` is a landmark declared further down (not yet known).
    bool declaredLater(const std::string& name) const {
        return laterLandmarks_.count(name) > 0 && !pointNames_.count(name);
    }

    // After the segments: the landmarks' segment names become indices, and an
    // OffsetPoint in an anatomical frame must not need itself or a later
    // landmark to build that frame.
    void resolveLandmarkSegments() {
        for (size_t k = 0; k < model_.landmarks.size(); ++k) {
            LandmarkDef& l = model_.landmarks[k];
            const Element& e = *landmarkElements_[k];
            if (!e.isGiven("segment")) continue;
            l.segment = model_.findSegment(e.getText("segment"));
            if (l.segment < 0) {
                errors_.add(e.at("segment"),
                            "no segment '" + e.getText("segment") + "' is declared in this model");
                continue;
            }
            if (l.kind != LandmarkDef::Kind::OffsetPoint ||
                l.frame != LandmarkDef::Frame::Anatomical)
                continue;
            const SegmentDef& s = model_.segments[l.segment];
            const AnatomicalFrameDef& a = s.anatomical;
            for (const std::string* p :
                 {&a.origin, &a.primary.from, &a.primary.to, &a.primary.from2, &a.primary.to2,
                  &a.secondary.from, &a.secondary.to, &a.secondary.from2, &a.secondary.to2}) {
                const int used = model_.findLandmark(*p);
                if (used >= static_cast<int>(k))
                    errors_.add(e.at("frame"), "landmark '" + l.name +
                                                   "' needs the anatomical frame of segment '" +
                                                   s.name + "', which uses landmark '" + *p +
                                                   "' (not declared above '" + l.name + "')");
            }
        }
    }

    void buildSegment(const Element& e) {
        SegmentDef s;
        s.name = e.getText("name");
        s.where = {e.getFile(), e.getLine()};
        if (!segmentNames_.insert(s.name).second)
            errors_.add(e.at("name"), "segment '" + s.name + "' is declared twice");
        // Missing pieces were reported by the document reader; build what is there.
        const Element* technical = e.findChild("TechnicalFrame");
        const Element* rule = technical ? technical->findChild("<TechnicalFrameRule>") : nullptr;
        s.technical =
            rule ? buildFrameRule(*rule) : std::make_shared<ThreeMarkerFrameRule>("", "", "", 1.0);
        if (const Element* a = e.findChild("AnatomicalFrame")) {
            s.anatomical.origin = a->getText("origin");
            s.anatomical.where = {a->getFile(), a->getLine()};
            const Element* primary = a->findChild("<PrimaryAxis>");
            const Element* secondary = a->findChild("<SecondaryAxis>");
            if (primary) s.anatomical.primary = buildAxis(*primary);
            if (secondary) s.anatomical.secondary = buildAxis(*secondary);
            if (primary && secondary && s.anatomical.primary.label == s.anatomical.secondary.label)
                errors_.add(a->at(), "the primary and secondary axes are both '" +
                                         std::string(1, toChar(s.anatomical.primary.label)) + "'");
        }
        model_.segments.push_back(std::move(s));
    }

    std::shared_ptr<const TechnicalFrameRule> buildFrameRule(const Element& e) {
        try {
            if (!e.getTypeInfo().makeFrameRule)
                throw Error(e.at(), "the type has no frame-rule factory");
            std::shared_ptr<const TechnicalFrameRule> rule = e.getTypeInfo().makeFrameRule(e);
            const std::vector<std::string>& m = rule->markerNames();
            for (size_t i = 0; i < m.size(); ++i)
                for (size_t k = i + 1; k < m.size(); ++k)
                    if (m[i] == m[k])
                        errors_.add(e.at(), "marker '" + m[i] + "' is used twice in one cluster");
            return rule;
        } catch (const Error& error) {
            errors_.add(error.where().file.empty() ? e.at() : error.where(), error.detail());
        } catch (const std::exception& error) {
            errors_.add(e.at(), std::string("the frame rule failed: ") + error.what());
        }
        return std::make_shared<ThreeMarkerFrameRule>("", "", "", 1.0);
    }

    AxisDef buildAxis(const Element& e) {
        AxisDef a;
        a.label =
            parseAxis(e.getText("axis")).value_or(Axis::X);  // a bad value is reported already
        a.where = {e.getFile(), e.getLine()};
        if (!e.getTypeInfo().findProperty("first_from")) {
            a.from = e.getText("from");
            a.to = e.getText("to");
            if (a.from == a.to)
                errors_.add(e.at(), "'from' and 'to' are the same point '" + a.from + "'");
            return a;
        }
        a.from = e.getText("first_from");
        a.to = e.getText("first_to");
        a.from2 = e.getText("second_from");
        a.to2 = e.getText("second_to");
        if (a.from == a.to)
            errors_.add(e.at("first_to"),
                        "'first_from' and 'first_to' are the same point '" + a.from + "'");
        if (a.from2 == a.to2)
            errors_.add(e.at("second_to"),
                        "'second_from' and 'second_to' are the same point '" + a.from2 + "'");
        if ((a.from == a.from2 && a.to == a.to2) || (a.from == a.to2 && a.to == a.from2))
            errors_.add(e.at(), "the two directions lie on one line (" + a.from + ", " + a.to +
                                    "): their cross product is zero");
        return a;
    }

    int findSegment(const Element& e, const char* role) {
        const std::string name = e.getText(role);
        const int index = model_.findSegment(name);
        if (index < 0)
            errors_.add(e.at(role), "no segment '" + name + "' is declared above this joint");
        return index;
    }

    void buildJoint(const Element& e) {
        JointDef j;
        j.name = e.getText("name");
        j.where = {e.getFile(), e.getLine()};
        if (!jointNames_.insert(j.name).second)
            errors_.add(e.at("name"), "joint '" + j.name + "' is declared twice");
        j.proximal = findSegment(e, "proximal");
        j.distal = findSegment(e, "distal");
        if (j.proximal >= 0 && j.proximal == j.distal)
            errors_.add(e.at(), "proximal and distal are the same segment");
        const std::string side = e.getText("side");
        j.side = side == "right" ? Side::Right : side == "left" ? Side::Left : Side::None;
        std::set<std::string> setNames;
        for (const Element* s : e.findChildren("<AngleConvention>"))
            j.angleSets.push_back(buildAngleSet(*s, setNames));
        model_.joints.push_back(std::move(j));
    }

    AngleSetDef buildAngleSet(const Element& e, std::set<std::string>& setNames) {
        AngleSetDef s;
        s.name = e.getText("name");
        s.where = {e.getFile(), e.getLine()};
        if (s.name == "valid" || s.name == "flags")
            errors_.add(e.at("name"),
                        "'" + s.name + "' is reserved for the joint's per-frame datasets");
        if (!setNames.insert(s.name).second)
            errors_.add(e.at("name"), "angle set '" + s.name + "' is declared twice");
        s.gimbalMargin_rad = e.getNumber("gimbal_margin_deg") * kDegToRad;
        s.continuous = e.getText("continuous") == "true";
        try {
            if (e.getTypeInfo().makeAngleConvention)
                s.convention = e.getTypeInfo().makeAngleConvention(e);
        } catch (const Error& error) {
            errors_.add(error.where().file.empty() ? e.at() : error.where(), error.detail());
        } catch (const std::exception& error) {
            errors_.add(e.at(), std::string("the angle convention failed: ") + error.what());
        }
        const RotationSequence* sequence = s.findSequence();
        std::set<long> rotations;
        std::set<std::string> names;
        const std::vector<const Element*> angles = e.findChildren("Angle");
        for (size_t c = 0; c < angles.size() && c < 3; ++c) {
            const Element& a = *angles[c];
            AngleDef& d = s.angles[c];
            const long rotation = a.getInteger("rotation");
            if (rotation < 1 || rotation > 3) continue;  // reported by the document reader
            if (!rotations.insert(rotation).second)
                errors_.add(a.at("rotation"),
                            "rotation " + std::to_string(rotation) + " is named twice");
            d.rotation = static_cast<int>(rotation) - 1;
            d.name = a.getText("name");
            if (!names.insert(d.name).second)
                errors_.add(a.at("name"), "angle '" + d.name + "' is declared twice");
            d.sign = a.getText("sign") == "-1" ? -1 : 1;
            d.offset_rad = a.getNumber("offset_deg") * kDegToRad;
            d.positive = a.getText("positive");
            d.where = {a.getFile(), a.getLine()};
            if (a.isGiven("axis") && sequence && d.rotation >= 0 && d.rotation < 3 &&
                parseAxis(a.getText("axis")) != sequence->axes[d.rotation])
                errors_.add(a.at("axis"),
                            "axis '" + a.getText("axis") + "' does not match rotation " +
                                std::to_string(rotation) + " of sequence " + sequence->axesName() +
                                " (axis '" + toChar(sequence->axes[d.rotation]) + "')");
        }
        return s;
    }

  public:
    std::set<std::string> laterLandmarks_;

  private:
    Model& model_;
    ErrorCollector& errors_;
    std::set<std::string> segmentNames_, jointNames_, pointNames_;
    std::vector<const Element*> landmarkElements_;  // parallel to model_.landmarks
};

}  // namespace

void buildModel(const Element& root, const std::string& text, Model& model,
                ErrorCollector& errors) {
    model.sourceFile = root.getFile();
    model.sourceText = text;
    if (root.getType() != "JointkinModel") return;  // no usable root: reported already
    ModelBuilder builder(model, errors);
    if (const Element* landmarks = root.findChild("Landmarks"))
        for (const Element* l : landmarks->findChildren("<Landmark>"))
            builder.laterLandmarks_.insert(l->getText("name"));
    builder.build(root);
}

Model buildModel(const Element& root, const std::string& text) {
    Model model;
    ErrorCollector errors;
    buildModel(root, text, model, errors);
    errors.throwIfAny();
    return model;
}

Model readModelText(const std::string& text, const std::string& path) {
    ErrorCollector errors;
    const Element root = readDocumentText(text, path, "JointkinModel", errors);
    Model model;
    buildModel(root, text, model, errors);
    errors.throwIfAny();
    return model;
}

Model readModelFile(const std::string& path) {
    return readModelText(readDocumentSource(path), path);
}

}  // namespace jointkin
