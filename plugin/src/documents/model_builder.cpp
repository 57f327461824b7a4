// Building the plain model types from a validated <JointkinModel> element.
// The structure (known elements and attributes, kinds of values, required
// ones) is checked by document.cpp; this file checks meaning: references
// between items, unique names, complete angle sets.
#include "documents/model_builder.h"

#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "documents/tracked_frame_type.h"
#include "jointkin/document.h"
#include "jointkin/error.h"
#include "jointkin/three_marker_frame.h"
#include "support/text.h"

namespace jointkin {
namespace {

class ModelBuilder {
  public:
    /// `laterLandmarks`: every landmark name of the document, so that a use
    /// before the declaration is reported as such.
    ModelBuilder(Model& model, ErrorCollector& errors, std::set<std::string> laterLandmarks)
        : model_(model), errors_(errors), laterLandmarks_(std::move(laterLandmarks)) {}

    void build(const Element& root) {
        model_.name = root.getText("name");
        if (const Element* d = root.findChild("Description")) model_.description = d->getBody();
        if (const Element* landmarks = root.findChild("Landmarks"))
            for (const Element* l : landmarks->findChildren("<Landmark>")) buildLandmark(*l);
        for (const Element* s : root.findChildren("Segment")) buildSegment(*s);
        resolveLandmarkSegments();
        for (const Element* j : root.findChildren("Joint")) buildJoint(*j);
        collectDeprecations(root);
    }

  private:
    // A warning for every deprecated attribute the document gives.
    void collectDeprecations(const Element& e) {
        for (const PropertyInfo& p : e.getTypeInfo().properties)
            if (!p.deprecated.empty() && e.isGiven(p.name))
                model_.warnings.push_back(formatErrorMessage(
                    e.at(p.name), "'" + p.name + "' is deprecated (" + p.deprecated + ")"));
        for (const Element& child : e.getChildren()) collectDeprecations(child);
    }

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
            const std::optional<std::vector<double>> offset = e.getNumbers("offset_m");
            if (!offset || offset->size() != 3)
                errors_.add(e.at("offset_m"), "'" + e.getText("offset_m") +
                                                  "' is not three numbers 'x y z' (metres)");
            else
                l.offset_m = SimTK::Vec3((*offset)[0], (*offset)[1], (*offset)[2]);
        } else if (type == "HipJointCentre") {
            l.kind = LandmarkDef::Kind::HipJointCentre;
            buildPelvisPoints(e, l);
            l.method =
                e.getText("method") == "bell" ? HipRegression::Bell : HipRegression::Harrington;
            l.side = e.getText("side") == "left" ? Side::Left : Side::Right;
        } else {
            // A built-in Landmark type without a builder here: a bug of this
            // version (Registry::add refuses extension landmarks).
            errors_.add(e.at(), "landmark type '" + type + "' cannot be built by this version");
        }
        for (size_t k = 0; k < l.points.size(); ++k) {
            const std::string& p = l.points[k];
            const char* attribute = l.kind == LandmarkDef::Kind::HipJointCentre
                                        ? listPelvisAttributes(l)[k]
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

    // The attributes of a HipJointCentre's points, in LandmarkDef::points order.
    static std::vector<const char*> listPelvisAttributes(const LandmarkDef& l) {
        if (l.points.size() == 3) return {"asis_right", "asis_left", "sacrum"};
        return {"asis_right", "asis_left", "psis_right", "psis_left"};
    }

    // Both ASIS and either both PSIS or one sacral marker, which stands for
    // the PSIS midpoint. Points are compared as what they resolve to
    // (Model::findMarkerWeights), so a Midpoint of one marker with itself is
    // that marker.
    void buildPelvisPoints(const Element& e, LandmarkDef& l) {
        const bool sacrum = e.isGiven("sacrum");
        const bool psis = e.isGiven("psis_right") || e.isGiven("psis_left");
        if (sacrum && psis)
            errors_.add(e.at("sacrum"), "landmark '" + l.name +
                                            "' gives a sacrum and PSIS: the sacral marker "
                                            "stands for the PSIS midpoint, give one or the other");
        else if (!sacrum && !(e.isGiven("psis_right") && e.isGiven("psis_left")))
            errors_.add(e.at(), "landmark '" + l.name +
                                    "' needs psis_right and psis_left, or sacrum (one sacral "
                                    "marker for the PSIS midpoint)");
        l.points = {e.getText("asis_right"), e.getText("asis_left")};
        if (sacrum)
            l.points.push_back(e.getText("sacrum"));
        else
            l.points.insert(l.points.end(), {e.getText("psis_right"), e.getText("psis_left")});
        const std::vector<const char*> attributes = listPelvisAttributes(l);
        std::vector<std::map<std::string, double>> resolved(l.points.size());
        for (size_t k = 0; k < l.points.size(); ++k)
            model_.findMarkerWeights(l.points[k], resolved[k]);
        for (size_t i = 0; i < l.points.size(); ++i)
            for (size_t k = i + 1; k < l.points.size(); ++k) {
                if (l.points[i].empty() || l.points[k].empty() ||
                    !isSameWeights(resolved[i], resolved[k]))
                    continue;
                const std::string same = l.points[i] == l.points[k]
                                             ? "'" + l.points[i] + "'"
                                             : "'" + l.points[i] + "' and '" + l.points[k] + "' (" +
                                                   describeWeights(resolved[i]) + ")";
                const bool bothPsis = attributes[i] == std::string("psis_right") &&
                                      attributes[k] == std::string("psis_left");
                errors_.add(
                    e.at(attributes[k]),
                    "landmark '" + l.name + "' uses one point, " + same + ", as " + attributes[i] +
                        " and " + attributes[k] +
                        (bothPsis ? ": for one sacral marker write sacrum=\"" +
                                        describeWeights(resolved[i]) + "\" in place of the two PSIS"
                                  : ""));
            }
    }

    static bool isSameWeights(const std::map<std::string, double>& a,
                              const std::map<std::string, double>& b) {
        if (a.size() != b.size()) return false;
        for (auto i = a.begin(), k = b.begin(); i != a.end(); ++i, ++k)
            if (i->first != k->first || std::abs(i->second - k->second) > 1e-12) return false;
        return true;
    }

    // "SACR" for one marker, "0.5 A + 0.5 B" for a combination.
    static std::string describeWeights(const std::map<std::string, double>& weights) {
        if (weights.size() == 1 && std::abs(weights.begin()->second - 1) <= 1e-12)
            return weights.begin()->first;
        std::string text;
        for (const auto& [name, weight] : weights)
            text += (text.empty() ? "" : " + ") + text::formatNumber(weight) + " " + name;
        return text;
    }

    void buildWeights(const Element& e, LandmarkDef& l) {
        const std::optional<std::vector<double>> weights = e.getNumbers("weights");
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
            errors_.add(e.at("weights"),
                        "the weights sum to " + text::formatNumber(sum) +
                            ", not 1 (otherwise the point depends on the lab's origin)");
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
        const Element* anatomical = e.findChild("AnatomicalFrame");
        const Element* tracked = e.findChild("TrackedAnatomicalFrame");
        if (tracked ? technical || anatomical : !technical || !anatomical)
            errors_.add(e.at(), "segment '" + s.name +
                                    "' needs a TechnicalFrame and an AnatomicalFrame, or a "
                                    "TrackedAnatomicalFrame alone");
        const Element* rule = technical ? technical->findChild("<TechnicalFrameRule>") : nullptr;
        s.technical = rule ? buildFrameRule(*rule) : nullptr;
        if (anatomical) s.anatomical = buildAnatomicalFrame(*anatomical);
        if (tracked) {
            s.anatomical = buildAnatomicalFrame(*tracked);
            s.tracked = true;
            s.technical = buildTrackedFrameRule(*tracked, s.anatomical, model_, errors_);
        }
        if (!s.technical) s.technical = std::make_shared<ThreeMarkerFrameRule>("", "", "", 1.0);
        model_.segments.push_back(std::move(s));
    }

    // The origin and axes of an AnatomicalFrame or TrackedAnatomicalFrame.
    AnatomicalFrameDef buildAnatomicalFrame(const Element& a) {
        AnatomicalFrameDef frame;
        frame.origin = a.getText("origin");
        frame.where = {a.getFile(), a.getLine()};
        const Element* primary = a.findChild("<PrimaryAxis>");
        const Element* secondary = a.findChild("<SecondaryAxis>");
        if (primary) frame.primary = buildAxis(*primary);
        if (secondary) frame.secondary = buildAxis(*secondary);
        if (primary && secondary && frame.primary.label == frame.secondary.label)
            errors_.add(a.at(), "the primary and secondary axes are both '" +
                                    std::string(1, toChar(frame.primary.label)) + "'");
        return frame;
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

    // The index of the segment named by attribute `role`; -1, reported, if none.
    int resolveSegment(const Element& e, const char* role) {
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
        j.proximal = resolveSegment(e, "proximal");
        j.distal = resolveSegment(e, "distal");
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
        s.gimbalMargin_rad = e.getAngle("gimbal_margin_deg");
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
            d.offset_rad = a.getAngle("offset_deg");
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

    Model& model_;
    ErrorCollector& errors_;
    const std::set<std::string> laterLandmarks_;
    std::set<std::string> segmentNames_, jointNames_, pointNames_;
    std::vector<const Element*> landmarkElements_;  // parallel to model_.landmarks
};

}  // namespace

void buildModelItems(const Element& root, Model& model, ErrorCollector& errors) {
    std::set<std::string> landmarks;
    if (const Element* l = root.findChild("Landmarks"))
        for (const Element* landmark : l->findChildren("<Landmark>"))
            landmarks.insert(landmark->getText("name"));
    ModelBuilder(model, errors, std::move(landmarks)).build(root);
}

}  // namespace jointkin
