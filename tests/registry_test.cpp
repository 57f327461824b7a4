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
        if (p.required) {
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
    EXPECT_THROW(registry.add(makeTypeInfo("Segment", "Segment", "again")), Error);
    EXPECT_THROW(registry.add(makeTypeInfo("NoFactoryRule", "TechnicalFrameRule", "no factory")),
                 Error);
    TypeInfo convention =
        makeTypeInfo("NoAnglesConvention", "AngleConvention", "no Angle slot",
                     {{"name", ValueKind::Name, "", true, "", {}, -1e300, 1e300, ""}});
    convention.makeAngleConvention = [](const Element&) {
        return std::shared_ptr<const AngleConvention>();
    };
    EXPECT_THROW(registry.add(std::move(convention)), Error);
    EXPECT_EQ(registry.find("NoFactoryRule"), nullptr);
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
