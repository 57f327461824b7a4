// OpenSim .trc marker trials.
//
// Layout (line numbers 1-based, as in the error messages):
//   1  PathFileType  4  (X/Y/Z)  <name>
//   2  DataRate CameraRate NumFrames NumMarkers Units OrigDataRate ...
//   3  the values of line 2, column by column
//   4  Frame#  Time  M1 <empty> <empty>  M2 ...
//   5  X1 Y1 Z1 X2 ...
//   then, after an optional blank line, rows "frame time x y z x y z ...".
// The rate is DataRate (CameraRate without it), checked against the Time
// column by resolveTrialRate; time must increase strictly.
// A line containing a tab is split on tabs (empty cells kept, the standard);
// otherwise on runs of blanks, so names with spaces need tabs.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/trial_io.h"
#include "support/input_file.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {
namespace {

using text::equalsIgnoringCase;
using text::isMissingField;
using text::isWhitespace;
using text::parseNumber;
using text::trim;

bool isBlankLine(const std::string& line) {
    return trim(line).empty();
}

// Fields of one line; trailing empty fields (a row ending in tabs) are dropped
// so that they never count as extra columns.
std::vector<std::string> splitFields(const std::string& line) {
    std::vector<std::string> fields;
    if (line.find('\t') != std::string::npos) {
        size_t start = 0;
        while (true) {
            const size_t tab = line.find('\t', start);
            fields.push_back(trim(line.substr(start, tab - start)));
            if (tab == std::string::npos) break;
            start = tab + 1;
        }
    } else {
        size_t i = 0;
        while (i < line.size()) {
            while (i < line.size() && isWhitespace(line[i])) ++i;
            const size_t start = i;
            while (i < line.size() && !isWhitespace(line[i])) ++i;
            if (i > start) fields.push_back(line.substr(start, i - start));
        }
    }
    while (!fields.empty() && fields.back().empty()) fields.pop_back();
    return fields;
}

// Reads the file line by line, keeping the 1-based line number for messages.
class LineSource {
  public:
    explicit LineSource(const std::string& path) : in_(path, std::ios::binary) {}
    bool isOpen() const { return static_cast<bool>(in_); }
    int getLineNumber() const { return lineNumber_; }
    /// Next line without its '\r\n' / '\n', or false at the end of the file.
    bool readLine(std::string& line) {
        if (!std::getline(in_, line)) return false;
        ++lineNumber_;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (lineNumber_ == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // BOM
        return true;
    }

  private:
    std::ifstream in_;
    int lineNumber_ = 0;
};

// Value of header column `name` (line 2) from line 3, or nullopt if absent.
std::optional<std::string> findHeaderValue(const std::vector<std::string>& names,
                                           const std::vector<std::string>& values,
                                           const std::string& name) {
    for (size_t i = 0; i < names.size(); ++i)
        if (equalsIgnoringCase(names[i], name))
            return i < values.size() ? values[i] : std::string();
    return std::nullopt;
}

// Non-negative integer header value (NumFrames, NumMarkers), or nullopt if absent.
std::optional<long> parseHeaderCount(const std::string& path,
                                     const std::optional<std::string>& text,
                                     const std::string& name) {
    if (!text) return std::nullopt;
    const std::optional<double> value = parseNumber(*text);
    // The upper bound keeps the cast defined (found by fuzzing: 4e117).
    if (!value || *value < 0 || *value != std::floor(*value) || *value > 1e15)
        throw Error({path, 3, name, -1}, "not a whole number from 0 to 1e15: '" + *text + "'");
    return static_cast<long>(*value);
}

// The rate of header column DataRate, or CameraRate when DataRate is absent
// or blank; nullopt when neither has a value.
std::optional<DeclaredRate> findDeclaredRate(const std::string& path,
                                             const std::vector<std::string>& names,
                                             const std::vector<std::string>& values) {
    for (const char* name : {"DataRate", "CameraRate"}) {
        const std::optional<std::string> text = findHeaderValue(names, values, name);
        if (!text || text->empty()) continue;
        const std::optional<double> rate_hz = parseNumber(*text);
        if (!rate_hz)
            throw Error({path, 3, name, -1}, "expected a frame rate in Hz, got '" + *text + "'");
        return DeclaredRate{*rate_hz, name, {path, 3, name, -1}};
    }
    return std::nullopt;
}

// The lower median, so that of two rows "0" and "0.017" the finer counts.
double findMedian(std::vector<double> values) {
    if (values.empty()) return 0;
    const auto middle = values.begin() + static_cast<long>((values.size() - 1) / 2);
    std::nth_element(values.begin(), middle, values.end());
    return *middle;
}

}  // namespace

MarkerTrial readTrcTrial(const std::string& path, const TrialReadOptions& options) {
    checkInputFile(path, InputKind::Trial);
    LineSource source(path);
    if (!source.isOpen()) throw Error({path, 0, "", -1}, "cannot open the file");
    std::string line;
    const auto readHeaderLine = [&](const char* what) {
        if (!source.readLine(line))
            throw Error(
                {path, source.getLineNumber() + 1, "", -1},
                std::string("file ends before the header is complete (expected ") + what + ")");
        return splitFields(line);
    };

    const std::vector<std::string> pathLine = readHeaderLine("'PathFileType ...'");
    if (pathLine.empty() || !equalsIgnoringCase(pathLine[0], "PathFileType"))
        throw Error({path, 1, "", -1}, "not a TRC file: expected 'PathFileType' at the start");
    const std::vector<std::string> headerNames = readHeaderLine("the header names");
    const std::vector<std::string> headerValues = readHeaderLine("the header values");
    const std::vector<std::string> markerLine = readHeaderLine("'Frame# Time <markers>'");
    readHeaderLine("'X1 Y1 Z1 ...'");

    // Units: the header's own unit wins; an option that disagrees with it is an
    // error rather than a silent override.
    MarkerTrial trial;
    trial.sourceFile = path;
    const std::optional<std::string> unitText = findHeaderValue(headerNames, headerValues, "Units");
    resolveTrialUnit(unitText, options, {path, unitText ? 3 : 2, "Units", -1}, trial);
    const std::optional<DeclaredRate> declaredRate =
        findDeclaredRate(path, headerNames, headerValues);
    const std::optional<long> declaredFrames = parseHeaderCount(
        path, findHeaderValue(headerNames, headerValues, "NumFrames"), "NumFrames");
    const std::optional<long> declaredMarkers = parseHeaderCount(
        path, findHeaderValue(headerNames, headerValues, "NumMarkers"), "NumMarkers");

    if (markerLine.size() < 2 || !equalsIgnoringCase(markerLine[1], "Time"))
        throw Error({path, 4, "", -1}, "expected 'Frame#' and 'Time' as the first two columns");
    std::vector<std::string> labels;
    for (size_t i = 2; i < markerLine.size(); ++i) {
        if (markerLine[i].empty()) continue;
        if (std::find(labels.begin(), labels.end(), markerLine[i]) != labels.end())
            throw Error({path, 4, markerLine[i], -1}, "marker appears twice in the header");
        labels.push_back(markerLine[i]);
    }
    if (declaredMarkers && *declaredMarkers != static_cast<long>(labels.size()))
        throw Error({path, 4, "", -1}, "the header names " + std::to_string(labels.size()) +
                                           " markers, NumMarkers on line 3 says " +
                                           std::to_string(*declaredMarkers));

    // Data rows. A coordinate that is blank, NaN or past the end of a short row
    // is missing; one missing coordinate makes the whole sample NaN (x, y, z).
    // Exact zeros are kept as positions.
    const size_t markerCount = labels.size();
    const size_t fieldCount = 2 + 3 * markerCount;
    const double scale = metresPer(trial.fileUnit);
    std::vector<double> coordinates_m;     // frame after frame, 3 per marker
    std::vector<double> timeResolution_s;  // per row, from the printed decimals
    int previousLine = 0;
    std::string previousTime;
    while (source.readLine(line)) {
        if (isBlankLine(line)) continue;
        const int lineNumber = source.getLineNumber();
        const std::vector<std::string> fields = splitFields(line);
        const auto columnName = [&](size_t i) {
            std::string name = "column " + std::to_string(i + 1);
            if (i == 0) return name + " (Frame#)";
            if (i == 1) return name + " (Time)";
            return name + " (" + labels[(i - 2) / 3] + " " + "XYZ"[(i - 2) % 3] + ")";
        };
        if (fields.size() > fieldCount)
            throw Error({path, lineNumber, "column " + std::to_string(fieldCount + 1), -1},
                        "the row has " + std::to_string(fields.size()) +
                            " fields, the header declares " + std::to_string(fieldCount) +
                            " (Frame#, Time and 3 per marker)");
        for (size_t i = 0; i < 2; ++i)
            if (i >= fields.size() || !parseNumber(fields[i]))
                throw Error({path, lineNumber, columnName(i), -1},
                            "expected a number, got '" +
                                (i < fields.size() ? fields[i] : std::string()) + "'");
        const double time_s = *parseNumber(fields[1]);
        if (!trial.time_s.empty() && !(time_s > trial.time_s.back()))
            throw makeTimeOrderError(
                {path, lineNumber, columnName(1), static_cast<long>(trial.time_s.size())},
                fields[1], "line " + std::to_string(previousLine), previousTime);
        trial.time_s.push_back(time_s);
        timeResolution_s.push_back(text::findPrintedResolution(fields[1]));
        previousLine = lineNumber;
        previousTime = fields[1];
        for (size_t m = 0; m < markerCount; ++m) {
            double sample[3] = {kNaN, kNaN, kNaN};
            bool isMissing = false;
            for (size_t c = 0; c < 3; ++c) {
                const size_t i = 2 + 3 * m + c;
                if (i >= fields.size() || isMissingField(fields[i])) {
                    isMissing = true;
                    continue;
                }
                const std::optional<double> value = parseNumber(fields[i]);
                if (!value)
                    throw Error({path, lineNumber, columnName(i), -1},
                                "expected a number, blank or NaN, got '" + fields[i] + "'");
                sample[c] = *value * scale;
            }
            for (size_t c = 0; c < 3; ++c) coordinates_m.push_back(isMissing ? kNaN : sample[c]);
        }
    }
    const long frameCount = static_cast<long>(trial.time_s.size());
    if (frameCount == 0) throw Error({path, 0, "", -1}, "no data rows after the header");
    if (declaredFrames && *declaredFrames != frameCount)
        throw Error({path, 3, "NumFrames", -1},
                    "the header declares " + std::to_string(*declaredFrames) +
                        " frames, the file has " + std::to_string(frameCount) + " data rows");

    // Rows may print the time with different decimals ("0" for the first):
    // the median row's resolution stands for the column.
    resolveTrialRate(declaredRate, findMedian(std::move(timeResolution_s)), trial);

    for (size_t m = 0; m < markerCount; ++m) {
        Eigen::Matrix3Xd positions_m(3, frameCount);
        for (Eigen::Index f = 0; f < frameCount; ++f)
            for (Eigen::Index c = 0; c < 3; ++c)
                positions_m(c, f) = coordinates_m[(static_cast<size_t>(f) * markerCount + m) * 3 +
                                                  static_cast<size_t>(c)];
        trial.addMarker(labels[m], std::move(positions_m));
    }
    return trial;
}

}  // namespace jointkin
