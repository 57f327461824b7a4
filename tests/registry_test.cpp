// The type registry: templates printed for every built-in type are valid
// documents once their required values are filled in; registration rejects
// inconsistent types; the reader's structural errors name file and line.
#include "jointkin/registry.h"

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include "jointkin/document.h"
#include "jointkin/error.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

// A valid value for an empty (required) property, chosen from its kind only.
std::string makeFillValue(const PropertyInfo& p) {
    switch (p.kind) {
        case ValueKind::Name:
            return "n1";
        case ValueKind::Label:
            return "M1";
        case ValueKind::Labels:
            return "M1 M2";
        case ValueKind::Number:
        case ValueKind::Integer: {
            const double v = p.min > -1e299 ? p.min : (p.max < 1e299 ? p.max : 1.0);
            if (p.kind == ValueKind::Integer) return std::to_string(static_cast<long>(v));
            return std::to_string(v);
        }
        case ValueKind::Choice:
            return p.choices.front();
        case ValueKind::Path:
            return "trial.mat";
        case ValueKind::Text:
            return "text";
    }
    return "x";
}

void fillRequired(tinyxml2::XMLElement* e, const Registry& registry) {
    const TypeInfo* type = registry.find(e->Name());
    ASSERT_NE(type, nullptr) << e->Name();
    for (const PropertyInfo& p : type->properties)
        if (p.required || p.inTemplate) {
            ASSERT_NE(e->Attribute(p.name.c_str()), nullptr) << type->name << " " << p.name;
            e->SetAttribute(p.name.c_str(), makeFillValue(p).c_str());
        }
    for (tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
        fillRequired(c, registry);
}

TEST(Registry, EveryTemplateIsAValidDocumentOnceFilledIn) {
    const Registry& registry = Registry::get();
    ASSERT_GE(registry.list().size(), 20u);
    for (const TypeInfo* type : registry.list()) {
        const std::string text = printTemplate(*type, registry);
        tinyxml2::XMLDocument xml;
        ASSERT_EQ(xml.Parse(text.c_str()), tinyxml2::XML_SUCCESS) << text;
        ASSERT_NE(xml.RootElement(), nullptr);
        EXPECT_STREQ(xml.RootElement()->Name(), type->name.c_str());
        fillRequired(xml.RootElement(), registry);
        tinyxml2::XMLPrinter printer;
        xml.Print(&printer);
        EXPECT_NO_THROW(readDocumentText(printer.CStr(), "template.xml", type->name))
            << type->name << ":\n"
            << printer.CStr();
    }
}

TEST(Registry, TemplatesDocumentEveryProperty) {
    const TypeInfo* three = Registry::get().find("ThreeMarkerFrame");
    ASSERT_NE(three, nullptr);
    const std::string text = printTemplate(*three, Registry::get());
    for (const PropertyInfo& p : three->properties) {
        EXPECT_NE(text.find(p.name + " ("), std::string::npos) << text;
        EXPECT_NE(text.find(p.doc), std::string::npos) << text;
    }
    EXPECT_NE(text.find("min_angle_deg=\"1\""), std::string::npos) << text;  // default shown
    EXPECT_NE(text.find("origin=\"\""), std::string::npos) << text;          // required left empty
}

TEST(Registry, RejectsDuplicateAndIncompleteTypes) {
    Registry& registry = Registry::get();
    EXPECT_THROW(registry.add(TypeBuilder("Segment", "Segment").doc("again")), Error);
    EXPECT_THROW(registry.add(TypeBuilder("NoFactoryRule", "TechnicalFrameRule").doc("no factory")),
                 Error);
    // Built by hand: TypeBuilder::angleConvention() would supply the slot.
    TypeInfo convention = TypeBuilder("NoAnglesConvention", "AngleConvention")
                              .doc("no Angle slot")
                              .name("name", "")
                              .number("gimbal_margin_deg", "deg", "")
                              .choice("continuous", {"true", "false"}, "")
                              .build();
    convention.makeAngleConvention = [](const Element&) {
        return std::shared_ptr<const AngleConvention>();
    };
    EXPECT_THROW(registry.add(std::move(convention)), Error);
    EXPECT_EQ(registry.find("NoFactoryRule"), nullptr);
}

TEST(Registry, AngleConventionsNeedWhatModelBuilderReads) {
    // A hand-made convention without gimbal_margin_deg and continuous.
    TypeInfo convention = TypeBuilder("NoMarginConvention", "AngleConvention")
                              .doc("no gimbal_margin_deg")
                              .name("name", "")
                              .child("Angle", 3, 3, "")
                              .build();
    convention.makeAngleConvention = [](const Element&) {
        return std::shared_ptr<const AngleConvention>();
    };
    try {
        Registry::get().add(std::move(convention));
        ADD_FAILURE() << "registered a convention without gimbal_margin_deg";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'gimbal_margin_deg' (number, deg)"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_EQ(Registry::get().find("NoMarginConvention"), nullptr);
}

TEST(Registry, RefusesLandmarkTypesFromExtensions) {
    // Landmark kinds are built into ModelBuilder and the kinematics, so an
    // extension's would pass the registry and fail only when a model uses it.
    TypeInfo landmark;
    landmark.name = "ExtensionLandmark";
    landmark.category = "Landmark";
    landmark.doc = "a landmark kind this version cannot build";
    Registry& registry = Registry::get();
    registry.setOrigin("libsome_extension.so");
    std::string message;
    try {
        registry.add(landmark);
    } catch (const Error& e) {
        message = e.what();
    }
    registry.setOrigin("built-in");
    EXPECT_NE(message.find("libsome_extension.so"), std::string::npos) << message;
    EXPECT_NE(message.find("an extension cannot add a Landmark type"), std::string::npos)
        << message;
    EXPECT_NE(message.find("Midpoint, WeightedPoint, OffsetPoint, HipJointCentre"),
              std::string::npos)
        << message;
    EXPECT_EQ(registry.find("ExtensionLandmark"), nullptr);
}

TEST(TypeBuilder, NamedCallsFillEveryField) {
    const TypeInfo t = TypeBuilder("Example", "Test")
                           .doc("an example")
                           .label("required_label", "doc 1")
                           .number("angle_deg", "deg", "doc 2")
                           .byDefault("1")
                           .range(0, 45)
                           .choice("side", {"right", "left"}, "doc 3")
                           .optional()
                           .text("offset_m", "doc 4")
                           .unit("m")
                           .child("Angle", 0, kAnyNumber, "doc 5")
                           .takesText()
                           .build();
    EXPECT_EQ(t.name, "Example");
    EXPECT_EQ(t.category, "Test");
    EXPECT_EQ(t.doc, "an example");
    EXPECT_TRUE(t.takesText);
    ASSERT_EQ(t.properties.size(), 4u);
    const PropertyInfo& label = t.properties[0];
    EXPECT_EQ(label.kind, ValueKind::Label);
    EXPECT_TRUE(label.required);
    EXPECT_EQ(label.defaultValue, "");
    EXPECT_EQ(label.doc, "doc 1");
    const PropertyInfo& angle = t.properties[1];
    EXPECT_EQ(angle.kind, ValueKind::Number);
    EXPECT_EQ(angle.unit, "deg");
    EXPECT_FALSE(angle.required);
    EXPECT_EQ(angle.defaultValue, "1");
    EXPECT_EQ(angle.min, 0);
    EXPECT_EQ(angle.max, 45);
    const PropertyInfo& side = t.properties[2];
    EXPECT_EQ(side.kind, ValueKind::Choice);
    EXPECT_FALSE(side.required);
    EXPECT_EQ(side.defaultValue, "");
    EXPECT_EQ(side.choices, (std::vector<std::string>{"right", "left"}));
    EXPECT_EQ(t.properties[3].kind, ValueKind::Text);
    EXPECT_EQ(t.properties[3].unit, "m");
    ASSERT_EQ(t.children.size(), 1u);
    EXPECT_EQ(t.children[0].max, kAnyNumber);
    EXPECT_EQ(t.children[0].doc, "doc 5");
}

TEST(TypeBuilder, SuppliesWhatEveryAngleConventionShares) {
    const auto factory = [](const Element&) { return std::shared_ptr<const AngleConvention>(); };
    const TypeInfo bare = TypeBuilder("Bare", "AngleConvention")
                              .text("own", "its own")
                              .angleConvention(factory)
                              .build();
    std::vector<std::string> names;
    for (const PropertyInfo& p : bare.properties) names.push_back(p.name);
    EXPECT_EQ(names, (std::vector<std::string>{"name", "own", "gimbal_margin_deg", "continuous"}));
    ASSERT_EQ(bare.children.size(), 1u);
    EXPECT_EQ(bare.children[0].element, "Angle");
    EXPECT_EQ(bare.children[0].min, 3);
    EXPECT_EQ(bare.children[0].max, 3);
    // A convention's own declaration is kept, not replaced.
    const TypeInfo own = TypeBuilder("Own", "AngleConvention")
                             .number("gimbal_margin_deg", "deg", "its own margin")
                             .byDefault("2")
                             .angleConvention(factory)
                             .build();
    ASSERT_NE(own.findProperty("gimbal_margin_deg"), nullptr);
    EXPECT_EQ(own.findProperty("gimbal_margin_deg")->doc, "its own margin");
    EXPECT_EQ(own.findProperty("gimbal_margin_deg")->defaultValue, "2");
    // The built-in AngleSet is declared this way.
    const TypeInfo* set = Registry::get().find("AngleSet");
    ASSERT_NE(set, nullptr);
    EXPECT_EQ(set->properties.front().name, "name");
    EXPECT_NE(set->findProperty("continuous"), nullptr);
}

std::string readError(const std::string& text, const std::string& root) {
    try {
        readDocumentText(text, "doc.xml", root);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "no error for:\n" << text;
    return "";
}

TEST(Document, ReportsStructuralProblemsWithFileAndLine) {
    const std::string text =
        "<Landmarks>\n"
        "  <Midpoint name=\"A\" points=\"X Y\" colour=\"red\"/>\n"
        "  <Segment name=\"s\"/>\n"
        "  <Midpoint points=\"X Y\"/>\n"
        "  <Nonsense/>\n"
        "</Landmarks>\n";
    const std::string message = readError(text, "Landmarks");
    EXPECT_NE(message.find("doc.xml:2: <Midpoint colour=...>: unknown attribute 'colour'"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("doc.xml:3: <Segment>: element not allowed inside <Landmarks>"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("doc.xml:4: <Midpoint>: required attribute 'name' is missing"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("doc.xml:5: <Nonsense>: unknown element"), std::string::npos) << message;
    EXPECT_NE(message.find("4 problems"), std::string::npos) << message;
}

TEST(Document, DuplicateAttributesAndBadValuesAreErrors) {
    EXPECT_NE(
        readError("<Midpoint name=\"A\" name=\"B\" points=\"X Y\"/>", "Midpoint").find("doc.xml:1"),
        std::string::npos);
    const std::string number = readError(
        "<ThreeMarkerFrame origin=\"a\" axis=\"b\" plane=\"c\" min_angle_deg=\"2 degrees\"/>",
        "ThreeMarkerFrame");
    EXPECT_NE(number.find("'2 degrees' is not a number"), std::string::npos) << number;
    EXPECT_NE(number.find("in deg"), std::string::npos) << number;
    const std::string range =
        readError("<ThreeMarkerFrame origin=\"a\" axis=\"b\" plane=\"c\" min_angle_deg=\"95\"/>",
                  "ThreeMarkerFrame");
    EXPECT_NE(range.find("outside"), std::string::npos) << range;
    const std::string choice = readError("<Input units=\"furlong\"/>", "Input");
    EXPECT_NE(choice.find("'furlong' is not one of: mm, cm, m"), std::string::npos) << choice;
}

TEST(Document, FileAttributePullsAnElementFromAnotherFile) {
    const std::string dir = test::makeTestDir();
    test::writeTextFile(
        dir + "/landmarks.xml",
        "<Landmarks>\n  <Midpoint name=\"KJC\" points=\"LAT_KNEE MED_KNEE\"/>\n</Landmarks>\n");
    test::writeTextFile(dir + "/bad.xml",
                        "<Landmarks>\n  <Midpoint name=\"KJC\"/>\n</Landmarks>\n");
    // Relative to the including document's folder.
    const Element ok =
        readDocumentText("<Landmarks file=\"landmarks.xml\"/>", dir + "/doc.xml", "Landmarks");
    ASSERT_NE(ok.findChild("<Landmark>"), nullptr);
    EXPECT_EQ(ok.findChild("<Landmark>")->getText("name"), "KJC");
    EXPECT_EQ(ok.getFile(), dir + "/landmarks.xml");
    // Problems inside the included file name that file and its line.
    const std::string message = readError("<Landmarks file=\"" + dir + "/bad.xml\"/>", "Landmarks");
    EXPECT_NE(message.find("bad.xml:2: <Midpoint>: required attribute 'points'"), std::string::npos)
        << message;
    const std::string missing = readError("<Landmarks file=\"nowhere.xml\"/>", "Landmarks");
    EXPECT_NE(missing.find("nowhere.xml"), std::string::npos) << missing;
}

TEST(RegistryCli, PrintXmlAndInfo) {
    const test::CliResult list = test::runCli({"info"});
    EXPECT_EQ(list.exitCode, 0);
    EXPECT_NE(list.out.find("ThreeMarkerFrame [TechnicalFrameRule]"), std::string::npos)
        << list.out;
    const test::CliResult one = test::runCli({"info", "AngleSet"});
    EXPECT_EQ(one.exitCode, 0);
    EXPECT_NE(one.out.find("sequence (choice: XYZ"), std::string::npos) << one.out;
    const test::CliResult xml = test::runCli({"print-xml", "JointkinSetup"});
    EXPECT_EQ(xml.exitCode, 0);
    EXPECT_NE(xml.out.find("<JointkinSetup"), std::string::npos) << xml.out;
    EXPECT_EQ(test::runCli({"print-xml", "NoSuchType"}).exitCode, 1);
    EXPECT_EQ(test::runCli({"print-xml"}).exitCode, 2);
}

}  // namespace
}  // namespace jointkin
