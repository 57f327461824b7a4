#include "jointkin/model.h"

#include "jointkin/sequence_convention.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

}  // namespace jointkin
