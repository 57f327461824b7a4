// jointkin inspect: what a trial file holds, and an export to wide CSV.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "args.h"
#include "commands.h"
#include "jointkin/c3d_reader.h"
#include "jointkin/trial_io.h"
#include "jointkin/trial_summary.h"

namespace jointkin::cli {
namespace {

struct InspectOptions {
    std::string file, csvOut;
    std::optional<LengthUnit> unit;
};

std::string describeUnitSource(const std::string& source) {
    if (source == "file") return "declared by the file";
    return "from " + source;
}

void printTrialSummary(const TrialSummary& s, const TrialFormatInfo& format, bool isUnitAssumed) {
    std::printf("file:     %s\n", s.sourceFile.c_str());
    std::printf("format:   %s\n", format.name.c_str());
    std::printf("frames:   %ld\n", s.frameCount);
    if (std::isnan(s.rate_hz))
        std::printf("rate:     n/a (fewer than 2 frames)\n");
    else if (s.rateSource.empty())
        std::printf("rate:     %.6g Hz\n", s.rate_hz);
    else
        std::printf("rate:     %.6g Hz (from %s)\n", s.rate_hz, s.rateSource.c_str());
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

// A C3D file's points that are not markers (angles, forces ...) and its
// analog channels, each kind in a table of its own after the markers.
void printC3dChannels(const std::string& path) {
    for (const C3dChannelGroup& g : listC3dNonMarkerChannels(readC3dFile(path))) {
        const bool isAnalog = g.name == "ANALOG";
        std::string kind = g.name;  // "ANGLES" -> "angles"
        std::transform(kind.begin(), kind.end(), kind.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        std::printf(
            "\n%s: %zu %s at %.6g Hz (%s%s), not markers: jointkin run does not read "
            "them\n",
            kind.c_str(), g.labels.size(), isAnalog ? "channels" : "points", g.rate_hz,
            isAnalog ? "" : "POINT:", g.name.c_str());
        int width = 7;  // "channel"
        for (const std::string& label : g.labels)
            width = std::max(width, static_cast<int>(label.size()));
        if (isAnalog)
            std::printf("  %-*s  unit\n", width, "channel");
        else
            std::printf("  %-*s  %-6s  %8s\n", width, "point", "unit", "missing");
        for (size_t k = 0; k < g.labels.size(); ++k) {
            const char* unit = g.units[k].empty() ? "(none)" : g.units[k].c_str();
            if (isAnalog)
                std::printf("  %-*s  %s\n", width, g.labels[k].c_str(), unit);
            else
                std::printf("  %-*s  %-6s  %8ld\n", width, g.labels[k].c_str(), unit,
                            g.missingSamples[k]);
        }
    }
}

int inspect(const InspectOptions& o) {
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
    printTrialSummary(calcTrialSummary(trial), *format, isUnitAssumed);
    if (format->read == &readC3dTrial) printC3dChannels(o.file);
    if (!o.csvOut.empty()) {
        writeTrialCsv(trial, o.csvOut);
        std::printf("wrote %s (wide CSV, mm)\n", o.csvOut.c_str());
    }
    return kExitOk;
}

}  // namespace

Command addInspectCommand(CLI::App& app) {
    CLI::App* command = addCommand(
        app, "inspect", "what a trial file holds: labels, frames, rate, units, gaps",
        "jointkin inspect FILE [--units mm|cm|m] [--csv OUT.csv]",
        std::string("Prints what a trial file holds: format, frame count, rate and where it\n"
                    "came from (the file's declaration, checked against the time column, or the\n"
                    "time column), time range, unit and where it came from, and per marker the\n"
                    "number of missing samples. Of a C3D file also the points that are not markers\n"
                    "(POINT:ANGLES, FORCES, MOMENTS, POWERS ...) and the analog channels, with\n"
                    "their units; jointkin run reads only the markers.\n\n") +
            describeTrialFormatsForHelp() + "\n");
    const auto o = std::make_shared<InspectOptions>();
    command->add_option("FILE", o->file, "the trial file")->required();
    addLengthUnitOption(*command, o->unit,
                        "unit of a file that declares none (a file that\n"
                        "declares a different one is an error); a .csv\n"
                        "without it is read as mm");
    command
        ->add_option("--csv", o->csvOut,
                     "also write the trajectories as a wide CSV in mm\n"
                     "(missing samples as empty fields)")
        ->type_name("OUT.csv");
    return {command, [o] { return inspect(*o); }};
}

}  // namespace jointkin::cli
