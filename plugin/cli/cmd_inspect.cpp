// jointkin inspect: what a trial file holds, and an export to wide CSV.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"
#include "jointkin/trial_summary.h"

namespace jointkin::cli {
namespace {

struct InspectOptions {
    std::string file, csvOut;
    std::optional<LengthUnit> unit;
};

class UsageError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

void printInspectHelp() {
    std::printf(
        "usage: jointkin inspect FILE [--units mm|cm|m] [--csv OUT.csv]\n\n"
        "Prints what a trial file holds: format, frame count, rate (from the time\n"
        "column), time range, unit and where it came from, and per marker the number\n"
        "of missing samples. Files: .c3d, .trc, .csv (wide: time,<m>_X,<m>_Y,<m>_Z),\n"
        ".mat (v5 or v7.3).\n\n"
        "options:\n"
        "  --units mm|cm|m  unit of a file that declares none (a file that declares a\n"
        "                   different one is an error); a .csv without it is read as mm\n"
        "  --csv OUT.csv    also write the trajectories as a wide CSV in mm (missing\n"
        "                   samples as empty fields)\n"
        "  -h, --help       this text\n");
}

InspectOptions parseInspectOptions(const std::vector<std::string>& args) {
    InspectOptions o;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        const auto value = [&]() -> std::string {
            if (i + 1 >= args.size()) throw UsageError("option " + a + " needs a value");
            return args[++i];
        };
        if (a == "--units") {
            const std::string text = value();
            o.unit = parseLengthUnit(text);
            if (!o.unit) throw UsageError("--units '" + text + "' is not mm, cm or m");
        } else if (a == "--csv") {
            o.csvOut = value();
        } else if (a.size() > 1 && a[0] == '-') {
            throw UsageError("unknown option '" + a + "'");
        } else if (!o.file.empty()) {
            throw UsageError("one file at a time ('" + o.file + "' and '" + a + "')");
        } else {
            o.file = a;
        }
    }
    if (o.file.empty()) throw UsageError("a trial file is required");
    return o;
}

std::string describeUnitSource(const std::string& source) {
    if (source == "file") return "declared by the file";
    return "from " + source;
}

void printSummary(const TrialSummary& s, const TrialFormatInfo& format, bool isUnitAssumed) {
    std::printf("file:     %s\n", s.sourceFile.c_str());
    std::printf("format:   %s\n", format.name.c_str());
    std::printf("frames:   %ld\n", s.frameCount);
    if (std::isnan(s.rate_hz))
        std::printf("rate:     n/a (fewer than 2 frames)\n");
    else
        std::printf("rate:     %.6g Hz\n", s.rate_hz);
    if (s.frameCount > 0) std::printf("time:     %.3f s to %.3f s\n", s.firstTime_s, s.lastTime_s);
    std::printf("unit:     %s (%s)\n", toString(s.fileUnit),
                isUnitAssumed ? "assumed; the file declares none"
                              : describeUnitSource(s.unitSource).c_str());
    std::printf("markers:  %zu\n", s.labels.size());
    if (s.labels.empty()) return;
    int width = 6;  // "marker"
    for (const std::string& label : s.labels)
        width = std::max(width, static_cast<int>(label.size()));
    std::printf("  %-*s  %8s  %9s\n", width, "marker", "missing", "% missing");
    for (size_t m = 0; m < s.labels.size(); ++m) {
        const double percent = s.frameCount > 0 ? 100.0 * static_cast<double>(s.missingSamples[m]) /
                                                      static_cast<double>(s.frameCount)
                                                : 0.0;
        std::printf("  %-*s  %8ld  %8.1f%%\n", width, s.labels[m].c_str(), s.missingSamples[m],
                    percent);
    }
}

}  // namespace

int runInspect(const std::vector<std::string>& args) {
    for (const std::string& a : args)
        if (a == "--help" || a == "-h") {
            printInspectHelp();
            return kExitOk;
        }
    InspectOptions o;
    try {
        o = parseInspectOptions(args);
    } catch (const UsageError& e) {
        std::fprintf(stderr, "jointkin inspect: %s (see jointkin inspect --help)\n", e.what());
        return kExitUsage;
    }
    try {
        TrialReadOptions readOptions;
        readOptions.unit = o.unit;
        readOptions.unitSource = "--units";
        // A format without a place for units (CSV) would always need --units;
        // inspecting it should not, so it is read as mm and says so.
        const TrialFormatInfo* format = findTrialFormat(o.file);
        const bool isUnitAssumed = format && !o.unit && !format->canDeclareUnit;
        if (isUnitAssumed) {
            readOptions.unit = LengthUnit::Millimetre;
            readOptions.unitSource = "assumption";
        }
        const MarkerTrial trial = readTrial(o.file, readOptions);
        printSummary(calcTrialSummary(trial), *format, isUnitAssumed);
        if (!o.csvOut.empty()) {
            writeTrialCsv(trial, o.csvOut);
            std::printf("wrote %s (wide CSV, mm)\n", o.csvOut.c_str());
        }
        return kExitOk;
    } catch (const Error& e) {
        std::fprintf(stderr, "jointkin: error: %s\n", e.what());
        return kExitFailed;
    }
}

}  // namespace jointkin::cli
