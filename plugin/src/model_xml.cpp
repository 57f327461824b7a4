// Model documents: the built-in model types of the registry, and building the
// plain model types from a validated document. The structure (known elements
// and attributes, kinds of values, required ones) is checked by document.cpp;
// this file checks meaning: references between items, unique names, complete
// angle sets. Every shipped model in models/ is an example.
#include "jointkin/model_xml.h"

#include <fstream>
#include <set>
#include <sstream>

#include "builtin_types.h"
#include "jointkin/document.h"
#include "jointkin/error.h"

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

std::vector<std::string> makeSequenceNames() {
    return {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"};
}

std::shared_ptr<const TechnicalFrameRule> makeThreeMarkerRule(const Element& e) {
    return std::make_shared<ThreeMarkerFrameRule>(e.getText("origin"), e.getText("axis"),
                                                  e.getText("plane"),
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
    r.add(makeTypeInfo("Midpoint", "Landmark",
                       "The mean of two or more points (markers or landmarks above it).",
                       {makeName("landmark name, usable wherever a marker name is"),
                        {"points",
                         ValueKind::Labels,
                         "",
                         true,
                         "",
                         {},
                         -1e300,
                         1e300,
                         "markers or earlier landmarks, space separated"}},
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
    r.add(makeTypeInfo("AnatomicalFrame", "Frame",
                       "The anatomical frame (Acs) in the static trial: origin at a point, the "
                       "primary axis exactly along "
                       "its direction, the secondary orthogonalised against it, the third "
                       "completing a right-handed set.",
                       {makeLabel("origin", "marker or landmark")},
                       {{"PrimaryAxis", 1, 1, "kept exactly"},
                        {"SecondaryAxis", 1, 1, "orthogonalised against the primary"}}));
    for (const char* axis : {"PrimaryAxis", "SecondaryAxis"})
        r.add(makeTypeInfo(
            axis, "Axis", "A frame axis along the direction from one point to another.",
            {makeChoice("axis", {"x", "y", "z"}, "", "which axis of the frame"),
             makeLabel("from", "marker or landmark"), makeLabel("to", "marker or landmark")},
            {}));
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
                    "frames this close to gimbal lock are flagged")},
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
        for (const Element* j : root.findChildren("Joint")) buildJoint(*j);
    }

  private:
    void buildLandmark(const Element& e) {
        LandmarkDef l;
        l.name = e.getText("name");
        l.kind = LandmarkDef::Kind::Midpoint;
        l.points = e.getLabels("points");
        l.where = {e.getFile(), e.getLine()};
        if (l.points.size() < 2)
            errors_.add(e.at("points"), "landmark '" + l.name + "' needs at least two points");
        for (const std::string& p : l.points) {
            if (p == l.name)
                errors_.add(e.at("points"), "landmark '" + l.name + "' refers to itself");
            else if (declaredLater(p, model_.landmarks.size()))
                errors_.add(e.at("points"), "landmark '" + l.name + "' uses landmark '" + p +
                                                "', which is declared below it");
        }
        if (!pointNames_.insert(l.name).second)
            errors_.add(e.at("name"), "landmark '" + l.name + "' is declared twice");
        model_.landmarks.push_back(std::move(l));
    }

    // Whether `name` is a landmark declared at index >= `index` (not yet known).
    bool declaredLater(const std::string& name, size_t index) const {
        (void)index;
        return laterLandmarks_.count(name) > 0 && !pointNames_.count(name);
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
            const Element* primary = a->findChild("PrimaryAxis");
            const Element* secondary = a->findChild("SecondaryAxis");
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
        a.from = e.getText("from");
        a.to = e.getText("to");
        a.where = {e.getFile(), e.getLine()};
        if (a.from == a.to)
            errors_.add(e.at(), "'from' and 'to' are the same point '" + a.from + "'");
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
