// Model documents: the bundled right knee parses into the expected model, and
// every kind of document error is reported as one jointkin::Error naming the
// file, the line of the offending element and the offending item. Most error
// documents are models/knee_right.xml with one edit, so the line of the edit is
// known from the text itself (findLine), independent of the parser.
#include "jointkin/model_xml.h"
#include "jointkin/three_marker_frame.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "jointkin/error.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using test::replaceFirst;

const char* const kInlineFile = "inline.xml";
const double kDegToRad = SimTK::Pi / 180;

std::string readKneeText() {
    return test::readTextFile(test::sourcePath("models/knee_right.xml"));
}

/// 1-based line of the first occurrence of `needle` in `text` (0 if absent).
int findLine(const std::string& text, const std::string& needle) {
    const size_t at = text.find(needle);
    if (at == std::string::npos) {
        ADD_FAILURE() << "'" << needle << "' does not occur in the document";
        return 0;
    }
    int line = 1;
    for (size_t i = 0; i < at; ++i)
        if (text[i] == '\n') ++line;
    return line;
}

/// The message of the jointkin::Error that parsing `text` must throw.
std::string readModelError(const std::string& text) {
    try {
        readModelText(text, kInlineFile);
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw a std::exception that is not jointkin::Error: " << e.what();
        return "";
    }
    ADD_FAILURE() << "the document parsed without an error";
    return "";
}

::testing::AssertionResult contains(const std::string& message, const std::string& piece) {
    if (message.find(piece) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "'" << piece << "' is not in the message:\n" << message;
}

/// The message names the file with the line ("inline.xml:59") and `name`.
void expectNamesLineAndItem(const std::string& message, int line, const std::string& name) {
    EXPECT_TRUE(contains(message, std::string(kInlineFile) + ":" + std::to_string(line)));
    EXPECT_TRUE(contains(message, name));
}

// ---------------------------------------------------------------------------
// The bundled model.

TEST(ModelXml, ReadsTheBundledRightKnee) {
    const std::string path = test::sourcePath("models/knee_right.xml");
    const Model model = readModelFile(path);
    EXPECT_EQ(model.name, "knee_right");
    EXPECT_EQ(model.sourceFile, path);
    EXPECT_EQ(model.sourceText, readKneeText());
    EXPECT_FALSE(model.description.empty());

    ASSERT_EQ(model.landmarks.size(), 2u);
    EXPECT_EQ(model.landmarks[0].name, "KJC");
    EXPECT_EQ(model.landmarks[0].points, (std::vector<std::string>{"LAT_KNEE", "MED_KNEE"}));
    EXPECT_EQ(model.landmarks[1].name, "AJC");
    EXPECT_EQ(model.landmarks[1].points, (std::vector<std::string>{"LAT_ANKLE", "MED_ANKLE"}));
    EXPECT_EQ(model.findLandmark("AJC"), 1);
    EXPECT_EQ(model.findLandmark("HJC"), -1);

    ASSERT_EQ(model.segments.size(), 2u);
    EXPECT_EQ(model.segments[0].name, "thigh");
    EXPECT_EQ(model.segments[1].name, "shank");
    EXPECT_EQ(model.findSegment("shank"), 1);
    EXPECT_EQ(model.findSegment("foot"), -1);

    const SegmentDef& thigh = model.segments[0];
    ASSERT_TRUE(thigh.technical);
    EXPECT_STREQ(thigh.technical->typeName(), "ThreeMarkerFrame");
    // Order: origin, axis, plane.
    EXPECT_EQ(thigh.technical->markerNames(), (std::vector<std::string>{"T2", "T1", "T3"}));
    const auto* rule = dynamic_cast<const ThreeMarkerFrameRule*>(thigh.technical.get());
    ASSERT_NE(rule, nullptr);
    EXPECT_NEAR(rule->getMinAngle(), 1 * kDegToRad, test::tol::kRoundoff);
    EXPECT_EQ(model.segments[1].technical->markerNames(),
              (std::vector<std::string>{"S2", "S1", "S3"}));

    EXPECT_EQ(thigh.anatomical.origin, "KJC");
    EXPECT_EQ(thigh.anatomical.primary.label, Axis::Z);
    EXPECT_EQ(thigh.anatomical.primary.from, "KJC");
    EXPECT_EQ(thigh.anatomical.primary.to, "ASIS");
    EXPECT_EQ(thigh.anatomical.secondary.label, Axis::X);
    EXPECT_EQ(thigh.anatomical.secondary.from, "MED_KNEE");
    EXPECT_EQ(thigh.anatomical.secondary.to, "LAT_KNEE");
    EXPECT_EQ(model.segments[1].anatomical.primary.from, "AJC");
    EXPECT_EQ(model.segments[1].anatomical.primary.to, "KJC");

    ASSERT_EQ(model.joints.size(), 1u);
    const JointDef& knee = model.joints[0];
    EXPECT_EQ(knee.name, "knee");
    EXPECT_EQ(knee.proximal, 0);
    EXPECT_EQ(knee.distal, 1);
    EXPECT_EQ(knee.side, Side::Right);
    ASSERT_EQ(knee.angleSets.size(), 2u);

    const AngleSetDef& gs = knee.angleSets[0];
    EXPECT_EQ(gs.name, "grood_suntay");
    EXPECT_EQ(gs.findSequence()->axesName(), "XYZ");
    EXPECT_EQ(gs.findSequence()->type, RotationType::BodyFixed);
    EXPECT_NEAR(gs.gimbalMargin_rad, 1 * kDegToRad, test::tol::kRoundoff);
    const AngleSetDef& zyx = knee.angleSets[1];
    EXPECT_EQ(zyx.name, "cardan_zyx");
    EXPECT_EQ(zyx.findSequence()->axesName(), "ZYX");
    EXPECT_EQ(zyx.findSequence()->type, RotationType::BodyFixed);

    const std::vector<std::string> names = {"flexion", "adduction", "internal_rotation"};
    const double signs[3] = {-1, 1, 1};
    const int gsRotations[3] = {0, 1, 2};   // XYZ: flexion is rotation 1 (about x)
    const int zyxRotations[3] = {2, 1, 0};  // ZYX: flexion is rotation 3 (about x)
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(gs.angles[c].name, names[c]);
        EXPECT_EQ(zyx.angles[c].name, names[c]);
        EXPECT_EQ(gs.angles[c].sign, signs[c]);
        EXPECT_EQ(zyx.angles[c].sign, signs[c]);
        EXPECT_EQ(gs.angles[c].rotation, gsRotations[c]);
        EXPECT_EQ(zyx.angles[c].rotation, zyxRotations[c]);
        EXPECT_EQ(gs.angles[c].offset_rad, 0);
    }
    EXPECT_EQ(gs.angles[0].positive, "knee flexed");
}

TEST(ModelXml, RecordsTheLineOfEachItem) {
    const std::string text = readKneeText();
    const Model model = readModelText(text, kInlineFile);
    EXPECT_EQ(model.sourceFile, kInlineFile);
    EXPECT_EQ(model.segments[1].where.file, kInlineFile);
    EXPECT_EQ(model.segments[1].where.line, findLine(text, "<Segment name=\"shank\">"));
    EXPECT_EQ(model.landmarks[1].where.line, findLine(text, "<Midpoint name=\"AJC\""));
    EXPECT_EQ(model.joints[0].where.line, findLine(text, "<Joint name=\"knee\""));
    EXPECT_EQ(model.joints[0].angleSets[1].where.line,
              findLine(text, "<AngleSet name=\"cardan_zyx\""));
}

TEST(ModelXml, ListsTheMarkersEachTrialMustHold) {
    const Model model = readModelText(readKneeText(), kInlineFile);
    EXPECT_EQ(model.listDynamicMarkers(),
              (std::vector<std::string>{"T2", "T1", "T3", "S2", "S1", "S3"}));
    // Landmark names (KJC, AJC) are derived, not markers; PSIS is not used.
    EXPECT_EQ(model.listStaticMarkers(),
              (std::vector<std::string>{"T2", "T1", "T3", "S2", "S1", "S3", "LAT_KNEE", "MED_KNEE",
                                        "LAT_ANKLE", "MED_ANKLE", "ASIS"}));
}

TEST(ModelXml, MissingFileIsAnErrorNamingIt) {
    const std::string path = test::makeTestDir() + "/no_such_model.xml";
    try {
        readModelFile(path);
        FAIL() << "no Error";
    } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), path));
    }
}

// Only regular files are included: a FIFO would block the read forever,
// /dev/zero fill the memory (docs/inputs.md). The error names the including
// document's line and the file.
TEST(ModelXml, AnIncludeThatIsNoRegularFileIsRefusedAtOnce) {
    const std::string dir = test::makeTestDir();
    const std::string fifo = dir + "/segment.xml";
    const std::string text = test::readTextFile(test::sourcePath("models/knee_right.xml"));
    const size_t begin = text.find("<Segment "), end = text.find("</Segment>");
    ASSERT_NE(end, std::string::npos);
    const std::string model = dir + "/model.xml";
    test::writeTextFile(
        model, text.substr(0, begin) + "<Segment file=\"segment.xml\"/>" + text.substr(end + 10));
    test::expectErrorWithoutBlocking(fifo, [&] { readModelFile(model); },
                                     {model, "'" + fifo + "' is a FIFO (named pipe)",
                                      "only regular files are read as an XML document"});
    if (HasFailure()) return;  // the code before this check would read /dev/zero until it fails
    test::writeTextFile(
        model, text.substr(0, begin) + "<Segment file=\"/dev/zero\"/>" + text.substr(end + 10));
    test::expectError([&] { readModelFile(model); }, {model, "'/dev/zero' is a character device"});
}

// ---------------------------------------------------------------------------
// One test per document error.

TEST(ModelXmlError, MalformedXmlUnclosedTag) {
    // The thigh's <ThreeMarkerFrame .../> loses its '/': tinyxml2 reports the
    // mismatched element at the line where it starts.
    const std::string text =
        replaceFirst(readKneeText(), "min_angle_deg=\"1\"/>", "min_angle_deg=\"1\">");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "<ThreeMarkerFrame origin=\"T2\""),
                           "ThreeMarkerFrame");
    EXPECT_TRUE(contains(message, "malformed XML"));
}

TEST(ModelXmlError, MalformedXmlDocumentEndsInsideAnElement) {
    const std::string text =
        "<?xml version=\"1.0\"?>\n<JointkinModel name=\"m\">\n  <Segment name=\"thigh\">\n";
    const std::string message = readModelError(text);
    EXPECT_TRUE(contains(message, std::string(kInlineFile) + ":"));
    EXPECT_TRUE(contains(message, "malformed XML"));
}

TEST(ModelXmlError, WrongRootElement) {
    std::string text = replaceFirst(readKneeText(), "<JointkinModel name=", "<JointkinModle name=");
    text = replaceFirst(text, "</JointkinModel>", "</JointkinModle>");
    expectNamesLineAndItem(readModelError(text), findLine(text, "<JointkinModle"), "JointkinModle");
}

TEST(ModelXmlError, UnknownElement) {
    const std::string text =
        replaceFirst(readKneeText(), "</Landmarks>", "</Landmarks><Segmnt name=\"foot\"/>");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "<Segmnt"), "<Segmnt>");
    EXPECT_TRUE(contains(message, "unknown element"));
}

TEST(ModelXmlError, UnknownAttribute) {
    const std::string text = replaceFirst(readKneeText(), "origin=\"T2\"", "orgin=\"T2\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "orgin="), "'orgin'");
    EXPECT_TRUE(contains(message, "unknown attribute"));
}

TEST(ModelXmlError, MissingRequiredAttribute) {
    const std::string text = replaceFirst(readKneeText(), "plane=\"T3\" ", "");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "<ThreeMarkerFrame origin=\"T2\""), "'plane'");
    EXPECT_TRUE(contains(message, "missing"));
}

TEST(ModelXmlError, DuplicateSegmentName) {
    const std::string text =
        replaceFirst(readKneeText(), "<Segment name=\"shank\">", "<Segment name=\"thigh\" >");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "<Segment name=\"thigh\" >"),
                           "segment 'thigh' is declared twice");
}

TEST(ModelXmlError, JointReferencesUnknownSegment) {
    const std::string text = replaceFirst(readKneeText(), "distal=\"shank\"", "distal=\"shin\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "<Joint name=\"knee\""), "'shin'");
    EXPECT_TRUE(contains(message, "distal"));
}

TEST(ModelXmlError, SequenceWithFourAxes) {
    const std::string text = replaceFirst(readKneeText(), "sequence=\"XYZ\"", "sequence=\"XYX Z\"");
    expectNamesLineAndItem(readModelError(text), findLine(text, "<AngleSet name=\"grood_suntay\""),
                           "'XYX Z'");
}

TEST(ModelXmlError, SequenceWithRepeatedAdjacentAxis) {
    const std::string text = replaceFirst(readKneeText(), "sequence=\"ZYX\"", "sequence=\"XXY\"");
    expectNamesLineAndItem(readModelError(text), findLine(text, "<AngleSet name=\"cardan_zyx\""),
                           "'XXY'");
}

TEST(ModelXmlError, InvalidRotationType) {
    const std::string text =
        replaceFirst(readKneeText(), "rotation_type=\"body-fixed\"", "rotation_type=\"bodyfixed\"");
    expectNamesLineAndItem(readModelError(text), findLine(text, "<AngleSet name=\"grood_suntay\""),
                           "'bodyfixed'");
}

TEST(ModelXmlError, SignTwo) {
    const std::string text = replaceFirst(readKneeText(), "name=\"adduction\" sign=\"1\"",
                                          "name=\"adduction\" sign=\"2\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "sign=\"2\""), "sign");
    EXPECT_TRUE(contains(message, "<Angle sign=...>"));
}

TEST(ModelXmlError, AngleRotationFour) {
    const std::string text =
        replaceFirst(readKneeText(), "rotation=\"3\" axis=\"z\"", "rotation=\"4\" axis=\"z\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "rotation=\"4\""), "<Angle rotation=...>");
    EXPECT_TRUE(contains(message, "1, 2 or 3"));
}

TEST(ModelXmlError, DuplicateRotation) {
    // The internal_rotation of grood_suntay claims rotation 2 (axis y) as well.
    const std::string text =
        replaceFirst(readKneeText(), "rotation=\"3\" axis=\"z\"", "rotation=\"2\" axis=\"y\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message,
                           findLine(text, "rotation=\"2\" axis=\"y\" name=\"internal_rotation\""),
                           "rotation 2 is named twice");
}

TEST(ModelXmlError, AxisDoesNotMatchTheSequence) {
    const std::string text =
        replaceFirst(readKneeText(), "rotation=\"1\" axis=\"x\"", "rotation=\"1\" axis=\"y\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "rotation=\"1\" axis=\"y\""), "axis 'y'");
    EXPECT_TRUE(contains(message, "XYZ"));
}

TEST(ModelXmlError, OnlyTwoAngles) {
    // Comment out grood_suntay's third <Angle> (keeps every line in place).
    std::string text =
        replaceFirst(readKneeText(), "<Angle rotation=\"3\" axis=\"z\"", "<!-- rotation=\"3\"");
    text = replaceFirst(text, "positive=\"shank internally rotated\"/>",
                        "positive=\"shank internally rotated\" -->");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "<AngleSet name=\"grood_suntay\""),
                           "<AngleSet>");
    EXPECT_TRUE(contains(message, "found 2"));
}

TEST(ModelXmlError, MinAngleIsNotANumber) {
    const std::string text =
        replaceFirst(readKneeText(), "min_angle_deg=\"1\"", "min_angle_deg=\"one\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "min_angle_deg=\"one\""), "min_angle_deg");
    EXPECT_TRUE(contains(message, "'one' is not a number"));
}

TEST(ModelXmlError, LandmarkUsesALaterLandmark) {
    const std::string text =
        replaceFirst(readKneeText(), "points=\"LAT_KNEE MED_KNEE\"", "points=\"AJC LAT_KNEE\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "<Midpoint name=\"KJC\""), "'AJC'");
    EXPECT_TRUE(contains(message, "KJC"));
}

TEST(ModelXmlError, EmptyPoints) {
    const std::string text =
        replaceFirst(readKneeText(), "points=\"LAT_ANKLE MED_ANKLE\"", "points=\"\"");
    const std::string message = readModelError(text);
    expectNamesLineAndItem(message, findLine(text, "<Midpoint name=\"AJC\""), "points");
    EXPECT_TRUE(contains(message, "empty"));
}

TEST(ModelXmlError, ThreeErrorsAreReportedTogether) {
    std::string text = replaceFirst(readKneeText(), "min_angle_deg=\"1\"", "min_angle_deg=\"one\"");
    text = replaceFirst(text, "distal=\"shank\"", "distal=\"shin\"");
    text = replaceFirst(text, "name=\"adduction\" sign=\"1\"", "name=\"adduction\" sign=\"2\"");
    const int lines[3] = {findLine(text, "min_angle_deg=\"one\""),
                          findLine(text, "distal=\"shin\""), findLine(text, "sign=\"2\"")};
    const std::string message = readModelError(text);
    EXPECT_TRUE(contains(message, "3 problems"));
    int messageLines = 1;
    for (char c : message)
        if (c == '\n') ++messageLines;
    EXPECT_EQ(messageLines, 4) << message;  // the summary, then one line per problem
    for (int line : lines)
        EXPECT_TRUE(contains(message, std::string(kInlineFile) + ":" + std::to_string(line) + ":"));
    EXPECT_TRUE(contains(message, "'one'"));
    EXPECT_TRUE(contains(message, "'shin'"));
    EXPECT_TRUE(contains(message, "'2' is not one of: 1, -1"));
}

}  // namespace
}  // namespace jointkin
