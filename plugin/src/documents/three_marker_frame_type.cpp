// The ThreeMarkerFrame document type: which axis the second marker lies along
// and which plane the third spans, named by the attributes themselves
// (three_marker_frame.h). The old spelling axis=/plane= (x axis, x-z plane)
// is still read, with a deprecation warning (PropertyInfo::deprecated).
#include <memory>
#include <string>
#include <vector>

#include "documents/builtin_types.h"
#include "jointkin/document.h"
#include "jointkin/error.h"
#include "jointkin/three_marker_frame.h"

namespace jointkin {
namespace {

struct GivenAttribute {
    const char* name = nullptr;
    std::string marker;
};

// The one attribute of `names` the element gives; `old` (deprecated) counts as
// `oldMeans`. Throws naming every one given when there is not exactly one.
GivenAttribute findOneOf(const Element& e, const std::vector<const char*>& names, const char* old,
                         const char* oldMeans) {
    std::vector<const char*> given;
    for (const char* name : names)
        if (e.isGiven(name)) given.push_back(name);
    if (e.isGiven(old)) given.push_back(old);
    std::string list;
    for (const char* name : names) list += (list.empty() ? "" : ", ") + std::string(name);
    if (given.empty()) throw Error(e.at(), "give one of " + list);
    if (given.size() > 1)
        throw Error(e.at(given[1]),
                    "give only one of " + list + " (found " + given[0] + " and " + given[1] + ")");
    return {given[0] == old ? oldMeans : given[0], e.getText(given[0])};
}

std::shared_ptr<const TechnicalFrameRule> makeThreeMarkerRule(const Element& e) {
    const GivenAttribute axis = findOneOf(e, {"x_axis", "y_axis", "z_axis"}, "axis", "x_axis");
    const GivenAttribute plane =
        findOneOf(e, {"xy_plane", "xz_plane", "yz_plane"}, "plane", "xz_plane");
    const Axis a = *parseAxis(std::string(1, axis.name[0]));
    const std::string planeAxes(plane.name, 2);
    if (planeAxes.find(axis.name[0]) == std::string::npos)
        throw Error(e.at(e.isGiven(plane.name) ? plane.name : "plane"),
                    std::string(plane.name) + " does not hold the " + axis.name[0] + " axis (" +
                        axis.name +
                        "): the third marker must lie in a plane through the axis of the "
                        "second");
    const char other = planeAxes[0] == axis.name[0] ? planeAxes[1] : planeAxes[0];
    return std::make_shared<ThreeMarkerFrameRule>(e.getText("origin"), axis.marker, plane.marker,
                                                  e.getAngle("min_angle_deg"), a,
                                                  *parseAxis(std::string(1, other)));
}

}  // namespace

void registerThreeMarkerFrameType(Registry& r) {
    const char* const kAxisDoc =
        "marker the %s axis points to from the origin (give one of x_axis, y_axis, z_axis)";
    const char* const kPlaneDoc =
        "marker in the %s plane, on the + side of its axis other than the one above (give "
        "one plane holding that axis)";
    auto format = [](const char* pattern, const char* value) {
        std::string text(pattern);
        return text.replace(text.find("%s"), 2, value);
    };
    TypeBuilder type("ThreeMarkerFrame", "TechnicalFrameRule");
    type.doc(
            "Three markers, the source document's rule with its axes named: origin at `origin`; "
            "the axis of the <a>_axis attribute points to its marker; the marker of the "
            "<ab>_plane attribute lies in that plane, on the + side of its other axis; the "
            "third axis completes a right-handed frame. x_axis=A xz_plane=P is the document's "
            "x = unit(A - O), y = unit((P - O) x x), z = x x y.")
        .label("origin", "origin marker");
    for (const char* a : {"x", "y", "z"}) {
        type.label(std::string(a) + "_axis", format(kAxisDoc, a)).optional();
        if (a[0] == 'x') type.inTemplate();
    }
    for (const char* p : {"xy", "xz", "yz"}) {
        type.label(std::string(p) + "_plane", format(kPlaneDoc, p)).optional();
        if (std::string(p) == "xz") type.inTemplate();
    }
    type.label("axis", "marker the x axis points to")
        .deprecated("old spelling of x_axis")
        .label("plane", "marker fixing the x-z plane (on the +z side)")
        .deprecated("old spelling of xz_plane")
        .number("min_angle_deg", "deg",
                "frames whose markers are within this angle of a line are flagged degenerate")
        .byDefault("1")
        .range(0.001, 89.999)
        .frameRule(makeThreeMarkerRule);
    r.add(type);
}

}  // namespace jointkin
