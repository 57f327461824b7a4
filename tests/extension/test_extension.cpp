// A test extension library: a new technical-frame rule and a new angle
// convention, registered through the extension entry point and used from XML
// (tests/extension_test.cpp). Built three ways: as is, claiming another
// jointkin version (must be refused), and with a registration that throws
// (must be reported, not crash).
#include <cmath>
#include <memory>

#include "jointkin/document.h"
#include "jointkin/extension.h"
#include "jointkin/frames.h"
#include "jointkin/rules.h"

namespace {

// Like the document's rule, but with the origin at the cluster's centroid.
class CentroidFrameRule final : public jointkin::TechnicalFrameRule {
  public:
    CentroidFrameRule(std::string a, std::string b, std::string c) : markers_{a, b, c} {}
    const char* typeName() const override { return "CentroidFrame"; }
    const std::vector<std::string>& markerNames() const override { return markers_; }
    void calcPoses(const double* const* m, long n, SimTK::Transform* X_GcsLcs,
                   unsigned char* flags) const override {
        for (long f = 0; f < n; ++f) {
            const SimTK::Vec3 a(m[0][3 * f], m[0][3 * f + 1], m[0][3 * f + 2]);
            const SimTK::Vec3 b(m[1][3 * f], m[1][3 * f + 1], m[1][3 * f + 2]);
            const SimTK::Vec3 c(m[2][3 * f], m[2][3 * f + 1], m[2][3 * f + 2]);
            flags[f] = jointkin::calcThreeMarkerFrame(a, b, c, SimTK::Pi / 180, X_GcsLcs[f]);
            if (flags[f] == jointkin::FrameOk) X_GcsLcs[f].updP() = (a + b + c) / 3;
        }
    }

  private:
    std::vector<std::string> markers_;
};

// The rotation vector (axis times angle, radians) of the joint rotation.
class RotationVectorConvention final : public jointkin::AngleConvention {
  public:
    void calcAngles(const SimTK::Mat33* R, size_t n, double* q,
                    std::vector<double>&) const override {
        for (size_t i = 0; i < n; ++i) {
            const SimTK::Vec4 aa = SimTK::Rotation(R[i], true).convertRotationToAngleAxis();
            for (int k = 0; k < 3; ++k) q[3 * i + k] = aa[0] * aa[1 + k];
        }
    }
    bool isNearSingularity(const double* q, double margin_rad) const override {
        return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) >= SimTK::Pi - margin_rad;
    }
    // The default shifts each angle by 2 pi, which is no equivalent rotation
    // for a rotation vector: continuous="true" keeps the principal value.
    void calcNearestEquivalent(const double* q, const double*, double* nearest) const override {
        for (int k = 0; k < 3; ++k) nearest[k] = q[k];
    }
    std::vector<std::pair<std::string, std::string>> describe() const override {
        return {{"convention", "rotation vector (axis times angle)"}};
    }
    std::string describeBriefly() const override { return "rotation vector"; }
};

void registerTypes(jointkin::Registry& registry) {
#ifdef JOINTKIN_TEST_EXTENSION_THROWS
    throw std::runtime_error("this build of the test extension refuses to register");
#endif
    // One TypeBuilder per type: its element name and category, what it is,
    // its attributes, and the factory that makes the rule from an element.
    registry.add(jointkin::TypeBuilder("CentroidFrame", "TechnicalFrameRule")
                     .doc("The document's three-marker axes with the origin at the centroid of "
                          "the three markers.")
                     .label("a", "origin-side marker")
                     .label("b", "marker the x axis points to")
                     .label("c", "plane marker")
                     .frameRule([](const jointkin::Element& e) {
                         return std::make_shared<CentroidFrameRule>(e.getText("a"), e.getText("b"),
                                                                    e.getText("c"));
                     }));
    // An angle convention gets name, gimbal_margin_deg, continuous and its
    // three Angle children from the builder; it declares the two whose
    // meaning differs here.
    registry.add(
        jointkin::TypeBuilder("RotationVectorAngles", "AngleConvention")
            .doc("The joint rotation as a rotation vector: the unit axis times the "
                 "angle.")
            .number("gimbal_margin_deg", "deg", "frames this close to a half turn are flagged")
            .byDefault("1")
            .range(0, 45)
            .child("Angle", 3, 3, "the x, y and z components")
            .angleConvention([](const jointkin::Element&) {
                return std::make_shared<RotationVectorConvention>();
            }));
}

}  // namespace

JOINTKIN_EXTENSION("jointkin test extension", registerTypes)
