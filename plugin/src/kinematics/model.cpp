#include "jointkin/model.h"

#include "jointkin/sequence_convention.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace jointkin {

const RotationSequence* AngleSetDef::findSequence() const {
    const auto* s = dynamic_cast<const SequenceConvention*>(convention.get());
    return s ? &s->getSequence() : nullptr;
}

const char* toString(Side side) {
    switch (side) {
        case Side::Right:
            return "right";
        case Side::Left:
            return "left";
        case Side::None:
            return "none";
    }
    return "none";
}

int Model::findSegment(const std::string& segmentName) const {
    for (size_t s = 0; s < segments.size(); ++s)
        if (segments[s].name == segmentName) return static_cast<int>(s);
    return -1;
}

int Model::findLandmark(const std::string& landmarkName) const {
    for (size_t l = 0; l < landmarks.size(); ++l)
        if (landmarks[l].name == landmarkName) return static_cast<int>(l);
    return -1;
}

bool Model::findMarkerWeights(const std::string& point, std::map<std::string, double>& weights,
                              double scale) const {
    const int l = findLandmark(point);
    if (l < 0) {
        weights[point] += scale;
        return true;
    }
    const LandmarkDef& d = landmarks[l];
    if (d.kind != LandmarkDef::Kind::Midpoint && d.kind != LandmarkDef::Kind::WeightedPoint) {
        weights[point] += scale;
        return false;
    }
    bool linear = true;
    for (size_t k = 0; k < d.points.size(); ++k) {
        const double w = d.kind == LandmarkDef::Kind::Midpoint
                             ? 1.0 / static_cast<double>(d.points.size())
                             : (k < d.weights.size() ? d.weights[k] : 0.0);
        // A landmark refers only to earlier ones (the reader checks it), so this ends.
        if (d.points[k] != point)
            linear = findMarkerWeights(d.points[k], weights, scale * w) && linear;
    }
    return linear;
}

std::string Model::findStaticTrialNeed() const {
    auto at = [](const SourceLocation& where) {
        return " (" + where.file + ":" + std::to_string(where.line) + ")";
    };
    for (const SegmentDef& s : segments)
        if (!s.tracked) return "segment '" + s.name + "' is calibrated on it" + at(s.where);
    for (const LandmarkDef& l : landmarks)
        if (l.segment >= 0)
            return "landmark '" + l.name + "' is carried by a segment from it" + at(l.where);
    return "";
}

namespace {
void addUnique(std::vector<std::string>& names, const std::string& name) {
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
}
}  // namespace

std::vector<std::string> Model::listDynamicMarkers() const {
    std::vector<std::string> names;
    for (const SegmentDef& s : segments)
        for (const std::string& m : s.technical->markerNames()) addUnique(names, m);
    return names;
}

std::vector<std::string> Model::listStaticMarkers() const {
    std::vector<std::string> names = listDynamicMarkers();
    auto addPoint = [&](const std::string& point) {
        if (!point.empty() && findLandmark(point) < 0) addUnique(names, point);
    };
    for (const LandmarkDef& l : landmarks)
        for (const std::string& p : l.points) addPoint(p);
    for (const SegmentDef& s : segments) {
        const AnatomicalFrameDef& a = s.anatomical;
        for (const std::string* p :
             {&a.origin, &a.primary.from, &a.primary.to, &a.primary.from2, &a.primary.to2,
              &a.secondary.from, &a.secondary.to, &a.secondary.from2, &a.secondary.to2})
            addPoint(*p);
    }
    return names;
}

namespace {
std::string describeAxis(const AxisDef& a) {
    std::string text = "(" + a.to + " - " + a.from + ")";
    if (a.isCross()) text += " x (" + a.to2 + " - " + a.from2 + ")";
    return text;
}
}  // namespace

std::string describeModel(const Model& model) {
    std::ostringstream out;
    out << "model " << model.name << " (" << model.sourceFile << ")\n";
    for (const SegmentDef& s : model.segments) {
        out << "segment " << s.name << "\n";
        const std::vector<std::string> axes = s.technical->describeAxes();
        if (s.tracked) {
            out << "  anatomical frame, tracked (" << s.technical->typeName() << "):\n";
            for (const std::string& line : axes) out << "    " << line << "\n";
            continue;
        }
        out << "  technical frame (" << s.technical->typeName() << "):";
        if (axes.empty())
            for (const std::string& m : s.technical->markerNames()) out << " " << m;
        out << "\n";
        for (const std::string& line : axes) out << "    " << line << "\n";
        const AnatomicalFrameDef& a = s.anatomical;
        const int p = static_cast<int>(a.primary.label), q = static_cast<int>(a.secondary.label);
        out << "  anatomical frame (static trial):\n    origin " << a.origin << "\n    "
            << toChar(a.primary.label) << " = unit" << describeAxis(a.primary) << "\n    "
            << toChar(a.secondary.label) << " = unit" << describeAxis(a.secondary)
            << " made perpendicular to " << toChar(a.primary.label) << "\n    "
            << toChar(static_cast<Axis>(3 - p - q)) << " completes the right-handed frame\n";
    }
    for (const JointDef& j : model.joints) {
        out << "joint " << j.name << ": " << model.segments[j.proximal].name << " -> "
            << model.segments[j.distal].name << ", side " << toString(j.side) << "\n";
        for (const AngleSetDef& set : j.angleSets) {
            out << "  " << set.name << " (" << set.convention->describeBriefly() << "):";
            for (const AngleDef& a : set.angles)
                out << " " << a.name << " = " << (a.sign < 0 ? "-" : "+") << "q" << a.rotation + 1;
            out << "\n";
        }
    }
    for (const std::string& w : model.warnings) out << "warning: " << w << "\n";
    return out.str();
}

}  // namespace jointkin
