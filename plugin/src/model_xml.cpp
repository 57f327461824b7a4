// Model documents (XML) into plain model types. The element and attribute
// vocabulary is documented in models/README.md; every model file shipped in
// models/ is an example.
#include "jointkin/model_xml.h"

#include <tinyxml2.h>

#include <fstream>
#include <set>
#include <sstream>

#include "jointkin/error.h"
#include "xml_reader.h"

namespace jointkin {
namespace {

const double kDegToRad = SimTK::Pi / 180;
constexpr double kDefaultMinClusterAngle_deg = 1.0;
constexpr double kDefaultMinAxisAngle_deg = 1.0;
constexpr double kDefaultGimbalMargin_deg = 1.0;

// Names that become HDF5 group names: letters, digits, '_', '-', '.'.
bool isValidItemName(const std::string& name) {
    if (name.empty() || name[0] == '.') return false;
    for (char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
        if (!ok) return false;
    }
    return true;
}

class ModelParser {
  public:
    ModelParser(const std::string& file, Model& model) : file_(file), model_(model) {}

    void parseRoot(const tinyxml2::XMLElement& root) {
        if (std::string(root.Name()) != "JointkinModel") {
            errors_.add({file_, root.GetLineNum(), "<" + std::string(root.Name()) + ">", -1},
                        "the root element of a model must be <JointkinModel>");
            errors_.throwIfAny();
        }
        XmlElementReader r(root, file_, errors_);
        model_.name = requireItemName(r, "name");
        if (const std::optional<long> v = r.findInteger("format_version"); v && *v != 1)
            r.addError("format_version " + std::to_string(*v) +
                           " is not supported (this jointkin reads version 1)",
                       "format_version");
        r.rejectText();
        r.finish();
        for (const tinyxml2::XMLElement* c : r.children()) {
            const std::string name = c->Name();
            if (name == "Description")
                parseDescription(*c);
            else if (name == "Landmarks")
                parseLandmarks(*c);
            else if (name == "Segment")
                parseSegment(*c);
            else if (name == "Joint")
                parseJoint(*c);
            else
                addUnknownChild(*c, "JointkinModel", "Description, Landmarks, Segment, Joint");
        }
        checkLandmarkOrder();
        if (model_.segments.empty())
            errors_.add({file_, root.GetLineNum(), "<JointkinModel>", -1},
                        "the model has no <Segment>");
        if (model_.joints.empty())
            errors_.add({file_, root.GetLineNum(), "<JointkinModel>", -1},
                        "the model has no <Joint>");
        errors_.throwIfAny();
    }

  private:
    // Landmarks are evaluated in document order, so one may only use those above it.
    void checkLandmarkOrder() {
        for (size_t l = 0; l < model_.landmarks.size(); ++l)
            for (const std::string& p : model_.landmarks[l].points)
                if (const int used = model_.findLandmark(p); used >= static_cast<int>(l))
                    errors_.add(
                        {file_, model_.landmarks[l].where.line, model_.landmarks[l].name, -1},
                        "uses landmark '" + p + "', which is declared at or below it");
    }

    void addUnknownChild(const tinyxml2::XMLElement& child, const char* parent,
                         const char* allowed) {
        errors_.add(
            {file_, child.GetLineNum(), "<" + std::string(child.Name()) + ">", -1},
            std::string("unknown element inside <") + parent + "> (expected " + allowed + ")");
    }

    std::string requireItemName(XmlElementReader& r, const char* attribute) {
        const std::string name = r.requireString(attribute);
        if (!name.empty() && !isValidItemName(name))
            r.addError("'" + name + "' is not a valid name (use letters, digits, '_', '-', '.')",
                       attribute);
        return name;
    }

    void checkUnique(std::set<std::string>& seen, const std::string& name, XmlElementReader& r,
                     const char* what) {
        if (!name.empty() && !seen.insert(name).second)
            r.addError(std::string(what) + " '" + name + "' is declared twice", "name");
    }

    // A point name: a landmark declared above, or a marker of the static trial.
    std::string requirePoint(XmlElementReader& r, const char* attribute) {
        return r.requireString(attribute);
    }

    void parseDescription(const tinyxml2::XMLElement& e) {
        XmlElementReader r(e, file_, errors_);
        r.finish();
        if (!r.children().empty())
            addUnknownChild(*r.children().front(), "Description", "text only");
        model_.description = e.GetText() ? e.GetText() : "";
    }

    void parseLandmarks(const tinyxml2::XMLElement& e) {
        XmlElementReader r(e, file_, errors_);
        r.rejectText();
        r.finish();
        for (const tinyxml2::XMLElement* c : r.children()) {
            if (std::string(c->Name()) != "Midpoint") {
                addUnknownChild(*c, "Landmarks", "Midpoint");
                continue;
            }
            XmlElementReader lr(*c, file_, errors_);
            LandmarkDef l;
            l.kind = LandmarkDef::Kind::Midpoint;
            l.name = requireItemName(lr, "name");
            l.where = {file_, c->GetLineNum()};
            std::istringstream points(lr.requireString("points"));
            for (std::string p; points >> p;) {
                if (p == l.name) lr.addError("landmark '" + p + "' refers to itself", "points");
                l.points.push_back(p);
            }
            if (l.points.size() < 2 && !l.name.empty())
                lr.addError("a midpoint needs at least two points (space separated)", "points");
            checkUnique(pointNames_, l.name, lr, "landmark");
            lr.rejectText();
            lr.finish();
            model_.landmarks.push_back(std::move(l));
        }
    }

    void parseSegment(const tinyxml2::XMLElement& e) {
        XmlElementReader r(e, file_, errors_);
        SegmentDef s;
        s.name = requireItemName(r, "name");
        s.where = {file_, e.GetLineNum()};
        checkUnique(segmentNames_, s.name, r, "segment");
        r.rejectText();
        r.finish();
        bool haveTechnical = false, haveAnatomical = false;
        for (const tinyxml2::XMLElement* c : r.children()) {
            const std::string name = c->Name();
            if (name == "TechnicalFrame") {
                if (haveTechnical) addUnknownChild(*c, "Segment", "one TechnicalFrame only");
                haveTechnical = true;
                s.technical = parseTechnicalFrame(*c);
            } else if (name == "AnatomicalFrame") {
                if (haveAnatomical) addUnknownChild(*c, "Segment", "one AnatomicalFrame only");
                haveAnatomical = true;
                s.anatomical = parseAnatomicalFrame(*c);
            } else {
                addUnknownChild(*c, "Segment", "TechnicalFrame, AnatomicalFrame");
            }
        }
        if (!haveTechnical) r.addError("segment '" + s.name + "' has no <TechnicalFrame>");
        if (!haveAnatomical) r.addError("segment '" + s.name + "' has no <AnatomicalFrame>");
        model_.segments.push_back(std::move(s));
    }

    std::shared_ptr<const TechnicalFrameRule> parseTechnicalFrame(const tinyxml2::XMLElement& e) {
        XmlElementReader r(e, file_, errors_);
        r.rejectText();
        r.finish();
        std::shared_ptr<const TechnicalFrameRule> rule;
        const std::vector<const tinyxml2::XMLElement*> children = r.children();
        if (children.size() != 1)
            r.addError(
                "a <TechnicalFrame> holds exactly one frame rule (ThreeMarkerFrame), found " +
                std::to_string(children.size()));
        for (const tinyxml2::XMLElement* c : children) {
            if (std::string(c->Name()) != "ThreeMarkerFrame") {
                addUnknownChild(*c, "TechnicalFrame", "ThreeMarkerFrame");
                continue;
            }
            XmlElementReader fr(*c, file_, errors_);
            const std::string origin = requirePoint(fr, "origin");
            const std::string axis = requirePoint(fr, "axis");
            const std::string plane = requirePoint(fr, "plane");
            const double minAngle_deg =
                fr.findDouble("min_angle_deg").value_or(kDefaultMinClusterAngle_deg);
            if (minAngle_deg <= 0 || minAngle_deg >= 90)
                fr.addError("min_angle_deg must lie in (0, 90)", "min_angle_deg");
            if (!origin.empty() && (origin == axis || origin == plane || axis == plane))
                fr.addError("origin, axis and plane must be three different markers");
            fr.rejectText();
            fr.finish();
            rule = std::make_shared<ThreeMarkerFrameRule>(origin, axis, plane,
                                                          minAngle_deg * kDegToRad);
        }
        if (!rule) rule = std::make_shared<ThreeMarkerFrameRule>("", "", "", 1.0);
        return rule;
    }

    AxisDef parseAxis(const tinyxml2::XMLElement& e) {
        XmlElementReader r(e, file_, errors_);
        AxisDef a;
        a.where = {file_, e.GetLineNum()};
        const std::string label = r.requireString("axis");
        if (const std::optional<Axis> axis = jointkin::parseAxis(label))
            a.label = *axis;
        else if (!label.empty())
            r.addError("axis '" + label + "' is not x, y or z", "axis");
        a.from = requirePoint(r, "from");
        a.to = requirePoint(r, "to");
        if (!a.from.empty() && a.from == a.to) r.addError("'from' and 'to' are the same point");
        r.rejectText();
        r.finish();
        return a;
    }

    AnatomicalFrameDef parseAnatomicalFrame(const tinyxml2::XMLElement& e) {
        XmlElementReader r(e, file_, errors_);
        AnatomicalFrameDef a;
        a.where = {file_, e.GetLineNum()};
        a.origin = requirePoint(r, "origin");
        r.rejectText();
        r.finish();
        int primaries = 0, secondaries = 0;
        for (const tinyxml2::XMLElement* c : r.children()) {
            const std::string name = c->Name();
            if (name == "PrimaryAxis") {
                a.primary = parseAxis(*c);
                ++primaries;
            } else if (name == "SecondaryAxis") {
                a.secondary = parseAxis(*c);
                ++secondaries;
            } else {
                addUnknownChild(*c, "AnatomicalFrame", "PrimaryAxis, SecondaryAxis");
            }
        }
        if (primaries != 1 || secondaries != 1)
            r.addError(
                "an <AnatomicalFrame> needs exactly one <PrimaryAxis> and one <SecondaryAxis>");
        else if (a.primary.label == a.secondary.label)
            r.addError("the primary and secondary axes are both '" +
                       std::string(1, toChar(a.primary.label)) + "'");
        return a;
    }

    void parseJoint(const tinyxml2::XMLElement& e) {
        XmlElementReader r(e, file_, errors_);
        JointDef j;
        j.where = {file_, e.GetLineNum()};
        j.name = requireItemName(r, "name");
        checkUnique(jointNames_, j.name, r, "joint");
        const std::string proximal = r.requireString("proximal");
        const std::string distal = r.requireString("distal");
        j.proximal = model_.findSegment(proximal);
        j.distal = model_.findSegment(distal);
        if (!proximal.empty() && j.proximal < 0)
            r.addError("no segment '" + proximal + "' is declared above this joint", "proximal");
        if (!distal.empty() && j.distal < 0)
            r.addError("no segment '" + distal + "' is declared above this joint", "distal");
        if (j.proximal >= 0 && j.proximal == j.distal)
            r.addError("proximal and distal are the same segment");
        const std::string side = r.requireString("side");
        if (side == "right")
            j.side = Side::Right;
        else if (side == "left")
            j.side = Side::Left;
        else if (side == "none")
            j.side = Side::None;
        else if (!side.empty())
            r.addError("side '" + side + "' is not right, left or none", "side");
        r.rejectText();
        r.finish();
        std::set<std::string> setNames;
        for (const tinyxml2::XMLElement* c : r.children()) {
            if (std::string(c->Name()) != "AngleSet") {
                addUnknownChild(*c, "Joint", "AngleSet");
                continue;
            }
            j.angleSets.push_back(parseAngleSet(*c, setNames));
        }
        if (j.angleSets.empty()) r.addError("joint '" + j.name + "' has no <AngleSet>");
        if (j.angleSets.size() > static_cast<size_t>(kMaxAngleSetsPerJoint))
            r.addError("a joint holds at most " + std::to_string(kMaxAngleSetsPerJoint) +
                       " angle sets");
        model_.joints.push_back(std::move(j));
    }

    AngleSetDef parseAngleSet(const tinyxml2::XMLElement& e, std::set<std::string>& setNames) {
        XmlElementReader r(e, file_, errors_);
        AngleSetDef s;
        s.where = {file_, e.GetLineNum()};
        s.name = requireItemName(r, "name");
        if (s.name == "valid" || s.name == "flags")
            r.addError("'" + s.name + "' is reserved for the joint's per-frame datasets", "name");
        checkUnique(setNames, s.name, r, "angle set");
        const std::string axes = r.requireString("sequence");
        const std::string type = r.findString("rotation_type").value_or("body-fixed");
        const std::optional<RotationSequence> sequence = RotationSequence::parse(axes, type);
        if (sequence)
            s.sequence = *sequence;
        else if (!axes.empty())
            r.addError("sequence '" + axes + "' with rotation_type '" + type +
                       "' is not one of the twelve Euler/Cardan sequences (e.g. XYZ, ZYX, ZXZ) "
                       "with rotation_type body-fixed or space-fixed");
        const double margin_deg =
            r.findDouble("gimbal_margin_deg").value_or(kDefaultGimbalMargin_deg);
        if (margin_deg < 0 || margin_deg >= 45)
            r.addError("gimbal_margin_deg must lie in [0, 45)", "gimbal_margin_deg");
        s.gimbalMargin_rad = margin_deg * kDegToRad;
        r.rejectText();
        r.finish();
        std::set<long> rotationsSeen;
        std::set<std::string> angleNames;
        int count = 0;
        for (const tinyxml2::XMLElement* c : r.children()) {
            if (std::string(c->Name()) != "Angle") {
                addUnknownChild(*c, "AngleSet", "Angle");
                continue;
            }
            XmlElementReader ar(*c, file_, errors_);
            AngleDef a;
            a.where = {file_, c->GetLineNum()};
            const long rotation = ar.findInteger("rotation").value_or(0);
            if (!c->Attribute("rotation"))
                ar.addError("required attribute 'rotation' (1, 2 or 3) is missing");
            else if (rotation < 1 || rotation > 3)
                ar.addError("rotation must be 1, 2 or 3, not " + std::to_string(rotation),
                            "rotation");
            else if (!rotationsSeen.insert(rotation).second)
                ar.addError("rotation " + std::to_string(rotation) + " is named twice", "rotation");
            a.rotation = static_cast<int>(rotation) - 1;
            if (const std::optional<std::string> axis = ar.findString("axis");
                axis && sequence && a.rotation >= 0 && a.rotation < 3) {
                const std::optional<Axis> parsed = jointkin::parseAxis(*axis);
                if (!parsed || *parsed != sequence->axes[a.rotation])
                    ar.addError("axis '" + *axis + "' does not match rotation " +
                                    std::to_string(rotation) + " of sequence " +
                                    sequence->axesName() + " (axis '" +
                                    toChar(sequence->axes[a.rotation]) + "')",
                                "axis");
            }
            a.name = requireItemName(ar, "name");
            checkUnique(angleNames, a.name, ar, "angle");
            const double sign = ar.requireDouble("sign");
            if (c->Attribute("sign") && sign != 1 && sign != -1)
                ar.addError("sign must be 1 or -1, not " + std::string(c->Attribute("sign")),
                            "sign");
            a.sign = sign < 0 ? -1 : 1;
            a.offset_rad = ar.findDouble("offset_deg").value_or(0) * kDegToRad;
            a.positive = ar.findString("positive").value_or("");
            ar.rejectText();
            ar.finish();
            if (count < 3) s.angles[count] = a;
            ++count;
        }
        if (count != 3)
            r.addError("an <AngleSet> needs exactly three <Angle> elements, found " +
                       std::to_string(count));
        return s;
    }

    std::string file_;
    Model& model_;
    ErrorCollector errors_;
    std::set<std::string> segmentNames_, jointNames_, pointNames_;
};

}  // namespace

Model readModelText(const std::string& text, const std::string& path) {
    tinyxml2::XMLDocument document;
    parseXmlDocument(document, text, path);
    const tinyxml2::XMLElement* root = document.RootElement();
    if (!root) throw Error(ErrorContext{path, 0, "", -1}, "the document has no root element");
    Model model;
    model.sourceFile = path;
    model.sourceText = text;
    ModelParser(path, model).parseRoot(*root);
    return model;
}

Model readModelFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorContext{path, 0, "", -1}, "cannot open the model file");
    std::ostringstream text;
    text << in.rdbuf();
    return readModelText(text.str(), path);
}

}  // namespace jointkin
