// Wide CSV marker trials: one header line, then one row per frame.
//
//   time,T1_X,T1_Y,T1_Z,T2_X,...      line 1 (an optional UTF-8 BOM first)
//   0,263.9885,520.7175,708.1314,...  line 2: frame 0
//
// Fields are separated by commas, blanks around a field are ignored and a
// field may be double-quoted ("" inside quotes is one quote; a quoted field
// cannot span lines). Columns may come in any order; the axis suffix is
// matched in any case (_X or _x). Blank lines are skipped but still counted,
// so every line number in a message is the line an editor shows.
// The format carries no unit: TrialReadOptions gives it.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cctype>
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

// Fields of one line, trimmed and unquoted. Throws Error at `lineNumber` for a
// quote that is never closed.
std::vector<std::string> splitCsvFields(const std::string& line, const std::string& path,
                                        int lineNumber) {
    std::vector<std::string> fields;
    size_t i = 0;
    while (true) {
        while (i < line.size() && isWhitespace(line[i])) ++i;
        std::string field;
        if (i < line.size() && line[i] == '"') {
            const size_t opening = i++;
            bool isClosed = false;
            while (i < line.size()) {
                if (line[i] == '"') {
                    if (i + 1 < line.size() && line[i + 1] == '"') {
                        field += '"';
                        i += 2;
                        continue;
                    }
                    ++i;
                    isClosed = true;
                    break;
                }
                field += line[i++];
            }
            if (!isClosed)
                throw Error({path, lineNumber, "column " + std::to_string(fields.size() + 1), -1},
                            "the quote opened at character " + std::to_string(opening + 1) +
                                " is never closed");
            // Anything between the closing quote and the comma is kept, so a
            // stray character makes the field fail to parse rather than vanish.
            const size_t comma = line.find(',', i);
            field += trim(line.substr(i, comma - i));
            i = comma;
        } else {
            const size_t comma = line.find(',', i);
            field = trim(line.substr(i, comma - i));
            i = comma;
        }
        fields.push_back(field);
        if (i == std::string::npos) break;
        ++i;  // past the comma
    }
    return fields;
}

// What one header column holds.
struct CsvColumn {
    std::string name;  ///< as written in the header
    int marker = -1;   ///< index into the marker list; -1 for the time column
    int axis = 0;      ///< 0, 1, 2 for _X, _Y, _Z
};

// "column 3 (T1_Y)": both the position and the name, for messages.
std::string describeColumn(const std::vector<CsvColumn>& columns, size_t i) {
    std::string text = "column " + std::to_string(i + 1);
    if (i < columns.size() && !columns[i].name.empty()) text += " (" + columns[i].name + ")";
    return text;
}

}  // namespace

MarkerTrial readCsvTrial(const std::string& path, const TrialReadOptions& options) {
    checkInputFile(path, InputKind::Trial);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error({path, 0, "", -1}, "cannot open the file");
    int lineNumber = 0;
    std::string line;
    const auto readLine = [&]() {
        if (!std::getline(in, line)) return false;
        ++lineNumber;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (lineNumber == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // BOM
        return true;
    };

    MarkerTrial trial;
    trial.sourceFile = path;
    resolveTrialUnit(std::nullopt, options, {path, 1, "", -1}, trial);
    const double toMetres = metresPer(trial.fileUnit);

    // Header: every problem of the line in one pass.
    if (!readLine() || trim(line).empty())
        throw Error({path, 1, "", -1},
                    "expected a header 'time,<marker>_X,<marker>_Y,<marker>_Z,...' on line 1");
    const std::vector<std::string> names = splitCsvFields(line, path, 1);
    std::vector<CsvColumn> columns(names.size());
    std::vector<std::string> labels;
    std::vector<std::array<int, 3>> axisColumns;  // per marker: column of X, Y, Z or -1
    int timeColumn = -1;
    ErrorCollector problems;
    for (size_t i = 0; i < names.size(); ++i) {
        const std::string& name = names[i];
        CsvColumn& column = columns[i];
        column.name = name;
        const std::string item = describeColumn(columns, i);
        if (equalsIgnoringCase(name, "time")) {
            if (timeColumn >= 0)
                problems.add({path, 1, item, -1}, "a second time column (the first is column " +
                                                      std::to_string(timeColumn + 1) + ")");
            else
                timeColumn = static_cast<int>(i);
            continue;
        }
        const char suffix =
            name.size() > 2 && name[name.size() - 2] == '_'
                ? static_cast<char>(std::toupper(static_cast<unsigned char>(name.back())))
                : '\0';
        if (suffix != 'X' && suffix != 'Y' && suffix != 'Z') {
            problems.add({path, 1, item, -1},
                         name.empty() ? "the column has no name"
                                      : "neither 'time' nor <marker>_X, <marker>_Y or <marker>_Z");
            continue;
        }
        const std::string label = name.substr(0, name.size() - 2);
        const auto found = std::find(labels.begin(), labels.end(), label);
        column.marker = static_cast<int>(found - labels.begin());
        if (found == labels.end()) {
            labels.push_back(label);
            axisColumns.push_back({-1, -1, -1});
        }
        column.axis = suffix - 'X';
        int& slot =
            axisColumns[static_cast<size_t>(column.marker)][static_cast<size_t>(column.axis)];
        if (slot >= 0)
            problems.add({path, 1, item, -1}, "the same coordinate as column " +
                                                  std::to_string(slot + 1) + " (" +
                                                  names[static_cast<size_t>(slot)] + ")");
        else
            slot = static_cast<int>(i);
    }
    if (timeColumn < 0) problems.add({path, 1, "time", -1}, "the header has no 'time' column");
    for (size_t m = 0; m < labels.size(); ++m)
        for (int axis = 0; axis < 3; ++axis)
            if (axisColumns[m][static_cast<size_t>(axis)] < 0)
                problems.add({path, 1, labels[m] + "_" + "XYZ"[axis], -1},
                             "marker '" + labels[m] + "' has no " + "XYZ"[axis] + " column");
    if (labels.empty() && timeColumn >= 0)
        problems.add({path, 1, "", -1}, "the header names no marker (<marker>_X, _Y, _Z columns)");
    problems.throwIfAny();

    // Rows. One missing coordinate makes the whole sample NaN; exact zeros are
    // kept as positions.
    std::vector<std::vector<double>> coordinates_m(labels.size());  // per marker, x y z per frame
    int previousLine = 0;
    std::string previousTime;  // as written, for messages
    std::vector<double> row(columns.size());
    std::vector<bool> isMissing(labels.size());
    while (readLine()) {
        if (trim(line).empty()) continue;
        const std::vector<std::string> fields = splitCsvFields(line, path, lineNumber);
        if (fields.size() != columns.size()) {
            const bool isLong = fields.size() > columns.size();
            throw Error({path, lineNumber,
                         isLong ? "column " + std::to_string(columns.size() + 1)
                                : describeColumn(columns, fields.size()),
                         -1},
                        "the row has " + std::to_string(fields.size()) +
                            " fields, the header has " + std::to_string(columns.size()) +
                            " columns");
        }
        std::fill(isMissing.begin(), isMissing.end(), false);
        for (size_t i = 0; i < fields.size(); ++i) {
            const std::string& field = fields[i];
            const CsvColumn& column = columns[i];
            if (column.marker < 0) {
                const std::optional<double> t = parseNumber(field);
                if (!t)
                    throw Error({path, lineNumber, describeColumn(columns, i), -1},
                                "expected the time in seconds, got '" + field + "'");
                if (!trial.time_s.empty() && !(*t > trial.time_s.back()))
                    throw makeTimeOrderError({path, lineNumber, describeColumn(columns, i),
                                              static_cast<long>(trial.time_s.size())},
                                             field, "line " + std::to_string(previousLine),
                                             previousTime);
                row[i] = *t;
                previousTime = field;
                continue;
            }
            if (isMissingField(field)) {
                isMissing[static_cast<size_t>(column.marker)] = true;
                row[i] = kNaN;
                continue;
            }
            const std::optional<double> value = parseNumber(field);
            if (!value)
                throw Error({path, lineNumber, describeColumn(columns, i), -1},
                            "expected a number, blank or NaN, got '" + field + "'");
            row[i] = *value * toMetres;
        }
        trial.time_s.push_back(row[static_cast<size_t>(timeColumn)]);
        previousLine = lineNumber;
        for (size_t m = 0; m < labels.size(); ++m)
            for (size_t axis = 0; axis < 3; ++axis)
                coordinates_m[m].push_back(
                    isMissing[m] ? kNaN : row[static_cast<size_t>(axisColumns[m][axis])]);
    }
    if (in.bad()) throw Error({path, lineNumber, "", -1}, "read error");
    if (trial.time_s.empty()) throw Error({path, 0, "", -1}, "no data rows after the header");
    resolveTrialRate(std::nullopt, 0, trial);  // no declared rate: the time column's

    const Eigen::Index frameCount = static_cast<Eigen::Index>(trial.time_s.size());
    for (size_t m = 0; m < labels.size(); ++m)
        trial.addMarker(labels[m],
                        Eigen::Map<const Eigen::Matrix3Xd>(coordinates_m[m].data(), 3, frameCount));
    return trial;
}

}  // namespace jointkin
