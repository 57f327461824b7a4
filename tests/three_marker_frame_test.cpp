// ThreeMarkerFrame with its axes named: every documented construction gives
// the axes it says, on points placed along known axes; the old spelling is
// read with a deprecation warning; contradictory attributes are refused.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "jointkin/model_xml.h"
#include "jointkin/registry.h"
#include "jointkin/three_marker_frame.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;

std::string makeModel(const std::string& rule) {
    return R"(<?xml version="1.0"?>
<JointkinModel name="m">
  <Segment name="a">
    <TechnicalFrame>)" +
           rule + R"(</TechnicalFrame>
    <AnatomicalFrame origin="O">
      <PrimaryAxis axis="x" from="O" to="A"/>
      <SecondaryAxis axis="y" from="O" to="P"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="b">
    <TechnicalFrame><ThreeMarkerFrame origin="O" x_axis="A" xy_plane="P"/></TechnicalFrame>
    <AnatomicalFrame origin="O">
      <PrimaryAxis axis="x" from="O" to="A"/>
      <SecondaryAxis axis="y" from="O" to="P"/>
    </AnatomicalFrame>
  </Segment>
  <Joint name="j" proximal="a" distal="b" side="none">
    <AngleSet name="s" sequence="XYZ">
      <Angle rotation="1" name="q1" sign="1"/>
      <Angle rotation="2" name="q2" sign="1"/>
      <Angle rotation="3" name="q3" sign="1"/>
    </AngleSet>
  </Joint>
</JointkinModel>
)";
}

// The technical pose the model's rule builds from three points.
Transform calcPose(const TechnicalFrameRule& rule, const Vec3& o, const Vec3& a, const Vec3& p,
                   unsigned char& flag) {
    const double* markers[3] = {&o[0], &a[0], &p[0]};
    Transform X;
    rule.calcPoses(markers, 1, &X, &flag);
    return X;
}

TEST(ThreeMarkerFrame, EachNamedConstructionGivesTheAxesItSays) {
    // For every axis a and every plane holding it, with b the plane's other
    // axis: A on +a, P in the a-b plane on the +b side (and off the a axis).
    const char* const names = "xyz";
    std::mt19937_64 rng(7);
    int constructions = 0;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            if (a == b) continue;
            const std::string axis = std::string(1, names[a]) + "_axis";
            const std::string plane =
                std::string(1, names[std::min(a, b)]) + names[std::max(a, b)] + "_plane";
            const Model model = readModelText(makeModel("<ThreeMarkerFrame origin=\"O\" " + axis +
                                                        "=\"A\" " + plane + "=\"P\"/>"),
                                              "inline.xml");
            EXPECT_TRUE(model.warnings.empty()) << axis << " " << plane;
            const Transform X_GcsTruth(test::makeRandomRotation(rng), Vec3(0.3, -0.2, 1.1));
            Vec3 a_local(0), p_local(0);
            a_local[a] = 0.12;
            p_local[a] = -0.05;  // anywhere along a
            p_local[b] = 0.07;   // on the +b side
            unsigned char flag = 255;
            const Transform X = calcPose(*model.segments[0].technical, X_GcsTruth.p(),
                                         X_GcsTruth * a_local, X_GcsTruth * p_local, flag);
            ASSERT_EQ(flag, FrameOk) << axis << " " << plane;
            EXPECT_TRUE(test::rotationsNear(X.R(), X_GcsTruth.R(), test::tol::kExactAngle_rad))
                << axis << " " << plane;
            EXPECT_LT((X.p() - X_GcsTruth.p()).norm(), 1e-12);
            ++constructions;
        }
    EXPECT_EQ(constructions, 6);
}

TEST(ThreeMarkerFrame, TheDocumentsRuleIsXAxisAndXzPlaneAndDescribesItself) {
    // The source document: x = unit(T1 - T2), y = unit((T3 - T2) x x), z = x x y.
    const Model model = readModelText(
        makeModel(R"(<ThreeMarkerFrame origin="T2" x_axis="T1" xz_plane="T3"/>)"), "inline.xml");
    const Vec3 t1(0.3, 0.1, 0.2), t2(0.1, 0.05, 0.0), t3(0.15, 0.3, 0.1);
    const Vec3 x = (t1 - t2).normalize();
    const Vec3 y = SimTK::cross(t3 - t2, x).normalize();
    const Vec3 z = SimTK::cross(x, y);
    unsigned char flag = 255;
    const Transform X = calcPose(*model.segments[0].technical, t2, t1, t3, flag);
    ASSERT_EQ(flag, FrameOk);
    for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(X.R().asMat33()(r, 0), x[r], 1e-15);
        EXPECT_NEAR(X.R().asMat33()(r, 1), y[r], 1e-15);
        EXPECT_NEAR(X.R().asMat33()(r, 2), z[r], 1e-15);
    }
    const std::vector<std::string> expected = {"origin T2", "x = unit(T1 - T2)",
                                               "y = unit((T3 - T2) x x)",
                                               "z = x x y  (T3 on its + side)"};
    EXPECT_EQ(model.segments[0].technical->describeAxes(), expected);
}

TEST(ThreeMarkerFrame, TheOldSpellingReadsAsXAxisXzPlaneWithADeprecationWarning) {
    const std::string text = makeModel(R"(<ThreeMarkerFrame origin="O" axis="A" plane="P"/>)");
    const Model model = readModelText(text, "old.xml");
    const auto* rule = dynamic_cast<const ThreeMarkerFrameRule*>(model.segments[0].technical.get());
    ASSERT_NE(rule, nullptr);
    EXPECT_EQ(rule->getAxis(), Axis::X);
    EXPECT_EQ(rule->getPlaneAxis(), Axis::Z);
    ASSERT_EQ(model.warnings.size(), 2u);
    EXPECT_NE(model.warnings[0].find("old.xml:4"), std::string::npos) << model.warnings[0];
    EXPECT_NE(model.warnings[0].find("'axis' is deprecated (old spelling of x_axis)"),
              std::string::npos)
        << model.warnings[0];
    EXPECT_NE(model.warnings[1].find("old spelling of xz_plane"), std::string::npos);
    // The same frame as the new spelling.
    const Vec3 o(0, 0, 0), a(1, 0.2, 0), p(0.3, 0.1, 1);
    unsigned char f1 = 0, f2 = 0;
    const Model current = readModelText(
        makeModel(R"(<ThreeMarkerFrame origin="O" x_axis="A" xz_plane="P"/>)"), "new.xml");
    EXPECT_EQ(calcPose(*rule, o, a, p, f1).toMat44(),
              calcPose(*current.segments[0].technical, o, a, p, f2).toMat44());
}

TEST(ThreeMarkerFrame, APlaneWithoutTheAxisOrTwoAxesAreRefused) {
    test::expectError(
        [] {
            readModelText(makeModel(R"(<ThreeMarkerFrame origin="O" z_axis="A" xy_plane="P"/>)"),
                          "bad.xml");
        },
        {"bad.xml:4", "xy_plane does not hold the z axis"});
    test::expectError(
        [] {
            readModelText(
                makeModel(R"(<ThreeMarkerFrame origin="O" x_axis="A" y_axis="B" xy_plane="P"/>)"),
                "bad.xml");
        },
        {"bad.xml:4", "give only one of x_axis, y_axis, z_axis"});
    test::expectError(
        [] { readModelText(makeModel(R"(<ThreeMarkerFrame origin="O" x_axis="A"/>)"), "bad.xml"); },
        {"bad.xml:4", "give one of xy_plane, xz_plane, yz_plane"});
}

TEST(ThreeMarkerFrame, InfoPrintsEachSegmentsAxes) {
    const test::CliResult r = test::runCli({"info", test::sourcePath("models/knee_right.xml")});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("x = unit(T1 - T2)\n    y = unit((T3 - T2) x x)\n    z = x x y"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("z = unit(ASIS - KJC)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("grood_suntay (body-fixed XYZ): flexion = -q1"), std::string::npos);
    EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;  // shipped models are current
}

TEST(ThreeMarkerFrame, ItsTemplateAsksForTheDocumentsAxisAndPlaneNotTheOldSpelling) {
    const std::string text =
        printTemplate(*Registry::get().find("ThreeMarkerFrame"), Registry::get());
    EXPECT_NE(text.find("<ThreeMarkerFrame origin=\"\" x_axis=\"\" xz_plane=\"\""),
              std::string::npos)
        << text;
    EXPECT_EQ(text.find(" axis="), std::string::npos) << text;  // the old spelling: comment only
    EXPECT_NE(text.find("axis (label, optional, deprecated)"), std::string::npos) << text;
    // A Segment's template shows the calibrated pair of frames.
    const std::string segment = printTemplate(*Registry::get().find("Segment"), Registry::get());
    EXPECT_NE(segment.find("<TechnicalFrame>"), std::string::npos) << segment;
    EXPECT_NE(segment.find("<AnatomicalFrame "), std::string::npos) << segment;
}

}  // namespace
}  // namespace jointkin
