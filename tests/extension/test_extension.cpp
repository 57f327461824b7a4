// A test extension library: a new technical-frame rule and a new angle
// convention, registered through the extension entry point and used from XML
// (tests/extension_test.cpp). Built three ways: as is, claiming another
// jointkin version (must be refused), and with a registration that throws
// (must be reported, not crash).
#include <cmath>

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
    std::vector<std::pair<std::string, std::string>> describe() const override {
        return {{"convention", "rotation vector (axis times angle)"}};
    }
    std::string describeBriefly() const override { return "rotation vector"; }
};

void registerTypes(jointkin::Registry& registry) {
#ifdef JOINTKIN_TEST_EXTENSION_THROWS
    throw std::runtime_error("this build of the test extension refuses to register");
#endif
    using jointkin::PropertyInfo;
    using jointkin::ValueKind;
    jointkin::TypeInfo frame = jointkin::makeTypeInfo(
        "CentroidFrame", "TechnicalFrameRule",
        "The document's three-marker axes with the origin at the centroid of the three markers.",
        {{"a", ValueKind::Label, "", true, "", {}, -1e300, 1e300, "origin-side marker"},
         {"b", ValueKind::Label, "", true, "", {}, -1e300, 1e300, "marker the x axis points to"},
         {"c", ValueKind::Label, "", true, "", {}, -1e300, 1e300, "plane marker"}});
    frame.makeFrameRule = [](const jointkin::Element& e) {
        return std::make_shared<CentroidFrameRule>(e.getText("a"), e.getText("b"), e.getText("c"));
    };
    registry.add(std::move(frame));
    jointkin::TypeInfo angles = jointkin::makeTypeInfo(
        "RotationVectorAngles", "AngleConvention",
        "The joint rotation as a rotation vector: the unit axis times the angle.",
        {{"name", ValueKind::Name, "", true, "", {}, -1e300, 1e300, "dataset name"},
         {"gimbal_margin_deg",
          ValueKind::Number,
          "deg",
          false,
          "1",
          {},
          0,
          45,
          "frames this close to a half turn are flagged"}},
        {{"Angle", 3, 3, "the x, y and z components"}});
    angles.makeAngleConvention = [](const jointkin::Element&) {
        return std::make_shared<RotationVectorConvention>();
    };
    registry.add(std::move(angles));
}

}  // namespace

JOINTKIN_EXTENSION("jointkin test extension", registerTypes)
