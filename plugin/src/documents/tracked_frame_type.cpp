// The TrackedAnatomicalFrame document type: a segment's anatomical frame
// built from markers (or landmarks of them) in every frame, with no cluster
// and no calibration (tracked_frame.h).
#include "documents/tracked_frame_type.h"

#include <map>
#include <string>
#include <vector>

#include "jointkin/document.h"
#include "jointkin/error.h"
#include "jointkin/registry.h"
#include "jointkin/tracked_frame.h"

namespace jointkin {
namespace {

// The marker weights of `name`; false (reported) if it is a landmark that
// cannot be evaluated in every frame.
bool resolvePoint(const Element& e, const Model& model, const std::string& name,
                  std::map<std::string, double>& weights, ErrorCollector& errors) {
    if (model.findMarkerWeights(name, weights)) return true;
    errors.add(e.at(), "point '" + name +
                           "' cannot be built in every frame: a tracked frame takes markers and "
                           "Midpoint or WeightedPoint landmarks of them");
    return false;
}

}  // namespace

void registerTrackedFrameType(Registry& r) {
    r.add(TypeBuilder("TrackedAnatomicalFrame", "Frame")
              .doc("The anatomical frame (Acs) built from markers in every frame, with no "
                   "cluster and no calibration (a segment with it alone needs no static trial): "
                   "the construction of an AnatomicalFrame, its points markers or Midpoint or "
                   "WeightedPoint landmarks of markers. Frames where a point is missing or the "
                   "axes are parallel are flagged.")
              .label("origin", "marker or landmark of markers")
              .number("min_angle_deg", "deg",
                      "frames whose two directions are within this angle of parallel are "
                      "flagged degenerate")
              .byDefault("1")
              .range(0.001, 89.999)
              .child("<PrimaryAxis>", 1, 1, "kept exactly (PrimaryAxis or PrimaryCrossAxis)")
              .child("<SecondaryAxis>", 1, 1,
                     "orthogonalised against the primary (SecondaryAxis or SecondaryCrossAxis)"));
}

std::shared_ptr<const TechnicalFrameRule> buildTrackedFrameRule(const Element& e,
                                                                const AnatomicalFrameDef& frame,
                                                                const Model& model,
                                                                ErrorCollector& errors) {
    std::vector<std::string> markers;
    std::vector<TrackedPoint> points;
    bool ok = true;
    // The index of point `name` in `points`, added on first use; -1 for none.
    auto addPoint = [&](const std::string& name) {
        if (name.empty()) return -1;
        for (size_t k = 0; k < points.size(); ++k)
            if (points[k].name == name) return static_cast<int>(k);
        std::map<std::string, double> weights;
        ok = resolvePoint(e, model, name, weights, errors) && ok;
        TrackedPoint point{name, {}};
        for (const auto& [marker, weight] : weights) {
            int index = -1;
            for (size_t m = 0; m < markers.size(); ++m)
                if (markers[m] == marker) index = static_cast<int>(m);
            if (index < 0) {
                index = static_cast<int>(markers.size());
                markers.push_back(marker);
            }
            point.terms.emplace_back(index, weight);
        }
        points.push_back(std::move(point));
        return static_cast<int>(points.size()) - 1;
    };
    auto makeAxis = [&](const AxisDef& a) {
        return TrackedAxis{a.label, addPoint(a.from), addPoint(a.to), addPoint(a.from2),
                           addPoint(a.to2)};
    };
    const int origin = addPoint(frame.origin);
    const TrackedAxis primary = makeAxis(frame.primary);
    const TrackedAxis secondary = makeAxis(frame.secondary);
    if (!ok || origin < 0 || primary.from < 0 || secondary.from < 0) return nullptr;
    return std::make_shared<TrackedFrameRule>(std::move(markers), std::move(points), origin,
                                              primary, secondary, e.getAngle("min_angle_deg"));
}

}  // namespace jointkin
