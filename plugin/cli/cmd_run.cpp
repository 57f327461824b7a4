// jointkin run: one subject from the command line.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/model_xml.h"
#include "jointkin/result_file.h"
#include "jointkin/run.h"
#include "jointkin/setup.h"
#include "jointkin/trial_io.h"

namespace jointkin::cli {
namespace {

struct CommandOptions {
    std::string setupFile;
    std::string model, staticTrial, out, subject = "subject01";
    std::vector<std::string> trials;
    std::optional<LengthUnit> unit;
    AngleUnit angleUnit = AngleUnit::Degree;
    bool writePoses = true;
    bool quiet = false;
    jointkin::RunOptions run;
};

class UsageError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

CommandOptions parseRunOptions(const std::vector<std::string>& args) {
    CommandOptions o;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= args.size()) throw UsageError("option " + a + " needs a value");
            return args[++i];
        };
        if (a == "--model") {
            o.model = value();
        } else if (a == "--static") {
            o.staticTrial = value();
        } else if (a == "--trial") {
            o.trials.push_back(value());
        } else if (a == "--subject") {
            o.subject = value();
        } else if (a == "--out") {
            o.out = value();
        } else if (a == "--units") {
            const std::string text = value();
            o.unit = parseLengthUnit(text);
            if (!o.unit) throw UsageError("--units '" + text + "' is not mm, cm or m");
        } else if (a == "--angle-units") {
            const std::string text = value();
            const std::optional<AngleUnit> unit = parseAngleUnit(text);
            if (!unit) throw UsageError("--angle-units '" + text + "' is not deg or rad");
            o.angleUnit = *unit;
        } else if (a == "--jobs" || a == "-j") {
            const std::string text = value();
            o.run.jobs = std::atoi(text.c_str());
            if (o.run.jobs < 1) throw UsageError("--jobs '" + text + "' is not a positive number");
        } else if (a == "--shard") {
            const std::string text = value();
            if (std::sscanf(text.c_str(), "%d/%d", &o.run.shardIndex, &o.run.shardCount) != 2 ||
                o.run.shardCount < 1 || o.run.shardIndex < 1 || o.run.shardIndex > o.run.shardCount)
                throw UsageError("--shard '" + text + "' is not K/N with 1 <= K <= N");
        } else if (a == "--redo") {
            o.run.redo = true;
        } else if (a == "--no-poses") {
            o.writePoses = false;
        } else if (a == "--quiet" || a == "-q") {
            o.quiet = true;
        } else if (a.rfind("-", 0) == 0) {
            throw UsageError("unknown option '" + a + "'");
        } else if (o.setupFile.empty()) {
            o.setupFile = a;
        } else {
            throw UsageError("unexpected argument '" + a + "' (one setup file at most)");
        }
    }
    if (!o.setupFile.empty()) {
        if (!o.model.empty() || !o.staticTrial.empty() || !o.trials.empty() || !o.out.empty())
            throw UsageError("give a setup file or --model/--static/--trial/--out, not both");
        return o;
    }
    if (o.model.empty()) throw UsageError("--model is required");
    if (o.staticTrial.empty()) throw UsageError("--static is required");
    if (o.trials.empty()) throw UsageError("at least one --trial is required");
    if (o.out.empty()) throw UsageError("--out is required");
    if (o.subject.empty() || o.subject.find('/') != std::string::npos || o.subject[0] == '.')
        throw UsageError("--subject '" + o.subject + "' cannot be an HDF5 group name");
    return o;
}

// Progress on a terminal: one line rewritten in place.
class Progress {
  public:
    explicit Progress(bool enabled) : enabled_(enabled && ::isatty(STDERR_FILENO)) {}
    void show(const std::string& label, long done, long total) {
        if (!enabled_) return;
        std::fprintf(
            stderr, "\r  %s: %3.0f%% (%ld of %ld frames)", label.c_str(),
            total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0,
            done, total);
        if (done == total) std::fprintf(stderr, "\n");
        std::fflush(stderr);
    }

  private:
    bool enabled_;
};

void printAngleRow(const char* label, const JointAngles& angles, long frame, const AngleSetDef& set,
                   double scale) {
    std::printf("    %-14s", label);
    for (int c = 0; c < 3; ++c)
        std::printf(" %s %8.2f", set.angles[c].name.c_str(), angles.sets[0](frame, c) * scale);
    std::printf("\n");
}

// A setup equivalent to the command-line options: one subject.
Setup makeCommandLineSetup(const CommandOptions& o) {
    Setup setup;
    setup.model = readModelFile(o.model);
    setup.modelFile = o.model;
    setup.inputUnit = o.unit;
    setup.outputPath = o.out;
    setup.angleUnit = o.angleUnit;
    setup.writePoses = o.writePoses;
    SubjectSpec subject;
    subject.id = o.subject;
    subject.staticPath = o.staticTrial;
    for (const std::string& path : o.trials) {
        const std::string name = std::filesystem::path(path).stem().string();
        for (const TrialSpec& t : subject.trials)
            if (t.name == name)
                throw Error(
                    ErrorContext{path, 0, "trial '" + name + "'", -1},
                    "two trials of subject '" + o.subject + "' have this name (" + t.path + ")");
        subject.trials.push_back({path, name, {}});
    }
    setup.subjects.push_back(subject);
    return setup;
}

void printSummary(const Model& model, const SubjectResult& subject, AngleUnit angleUnit) {
    const double scale = 1 / radiansPer(angleUnit);
    const char* unit = toString(angleUnit);
    std::printf("subject %s: static posture from %s\n", subject.id.c_str(),
                subject.staticSource.path.c_str());
    for (size_t j = 0; j < model.joints.size(); ++j) {
        const AngleSetDef& set = model.joints[j].angleSets[0];
        std::printf("  %s (%s, %s, %s):\n", model.joints[j].name.c_str(), set.name.c_str(),
                    set.convention->describeBriefly().c_str(), unit);
        printAngleRow("static", subject.calibration.staticAngles[j], 0, set, scale);
    }
    for (const TrialResult& trial : subject.trials) {
        const long n = trial.markers->frameCount();
        std::printf("trial %s: %ld frames, %.3f s to %.3f s\n", trial.name.c_str(), n,
                    trial.markers->time_s.front(), trial.markers->time_s.back());
        for (size_t j = 0; j < model.joints.size(); ++j) {
            const JointDef& joint = model.joints[j];
            const JointAngles& angles = trial.kinematics.joints[j];
            long valid = 0;
            for (long f = 0; f < n; ++f) valid += angles.isValid(f) ? 1 : 0;
            std::printf("  %s: %ld of %ld frames valid\n", joint.name.c_str(), valid, n);
            for (size_t k = 0; k < joint.angleSets.size(); ++k) {
                const AngleSetDef& set = joint.angleSets[k];
                std::printf("    %s (%s, %s):\n", set.name.c_str(),
                            set.convention->describeBriefly().c_str(), unit);
                for (int c = 0; c < 3; ++c) {
                    double lo = INFINITY, hi = -INFINITY;
                    long at = -1;
                    for (long f = 0; f < n; ++f) {
                        const double v = angles.sets[k](f, c);
                        if (!std::isfinite(v)) continue;
                        lo = std::min(lo, v);
                        if (v > hi) hi = v, at = f;
                    }
                    if (at < 0) {
                        std::printf("      %-18s no valid frame\n", set.angles[c].name.c_str());
                        continue;
                    }
                    std::printf("      %-18s min %8.2f  peak %8.2f at %.3f s\n",
                                set.angles[c].name.c_str(), lo * scale, hi * scale,
                                trial.markers->time_s[at]);
                }
            }
        }
    }
}

}  // namespace

void printRunHelp() {
    std::printf(
        "usage: jointkin run --model MODEL.xml --static STATIC --trial DYNAMIC [--trial DYNAMIC "
        "...]\n"
        "                    [--subject ID] --out OUT.h5 [options]\n\n"
        "Calibrates every segment of MODEL on the static trial (several frames are\n"
        "averaged, ignoring missing samples), computes the joint angles of every frame\n"
        "of each dynamic trial and writes one HDF5 file (layout: docs/hdf5-layout.md).\n"
        "Trial files: .mat (v5 or v7.3), .trc. Trials are named by their file stem.\n\n"
        "options:\n"
        "  --subject ID         subject group name (default subject01)\n"
        "  --units mm|cm|m      unit of files that do not declare one (a file that does\n"
        "                       declare a different unit is an error)\n"
        "  --angle-units deg|rad  angle unit of the output (default deg)\n"
        "  --no-poses           leave out the per-frame segment poses\n"
        "  -j, --jobs N         compute N subjects at once (one writer)\n"
        "  --shard K/N          process share K of N of the subjects (merge the shard files\n"
        "                       with jointkin merge)\n"
        "  --redo               recompute subjects an earlier or interrupted run finished\n"
        "  -q, --quiet          no progress and no summary\n");
}

int runRun(const std::vector<std::string>& args, const std::string& commandLine) {
    for (const std::string& a : args)
        if (a == "--help" || a == "-h") {
            printRunHelp();
            return kExitOk;
        }
    CommandOptions o;
    try {
        o = parseRunOptions(args);
    } catch (const UsageError& e) {
        std::fprintf(stderr, "jointkin run: %s (see jointkin run --help)\n", e.what());
        return kExitUsage;
    }
    try {
        const Setup setup =
            o.setupFile.empty() ? makeCommandLineSetup(o) : readSetupFile(o.setupFile);
        Progress progress(!o.quiet);
        RunCallbacks callbacks;
        callbacks.progress = [&](const std::string& subject, const std::string& trial, long done,
                                 long total) { progress.show(subject + "/" + trial, done, total); };
        callbacks.warn = [](const std::string& message) {
            std::fprintf(stderr, "jointkin: warning: %s\n", message.c_str());
        };
        callbacks.subjectDone = [&](const Model& model, const SubjectResult& subject) {
            if (!o.quiet) printSummary(model, subject, setup.angleUnit);
        };
        if (o.run.jobs > 1) callbacks.progress = nullptr;  // per-subject lines instead
        callbacks.subjectsProgress = [&](int done, int total, long frames, double seconds) {
            if (o.quiet) return;
            const double rate = seconds > 0 ? static_cast<double>(frames) / seconds : 0;
            const double left = done > 0 ? seconds / done * (total - done) : 0;
            std::fprintf(stderr, "  subjects %d/%d done, %.0f frames/s, about %.0f s left\n", done,
                         total, rate, left);
        };
        const RunReport report = runSetup(setup, commandLine, callbacks, o.run);
        const int failed = report.countFailed();
        for (const SubjectOutcome& s : report.subjects)
            if (!s.ok)
                std::fprintf(stderr, "jointkin: subject %s failed: %s\n", s.id.c_str(),
                             s.error.c_str());
        int resumed = 0;
        for (const SubjectOutcome& s : report.subjects) resumed += s.resumed ? 1 : 0;
        if (resumed > 0 && !o.quiet)
            std::printf("%d subjects taken from an earlier run (--redo computes them again)\n",
                        resumed);
        if (failed == static_cast<int>(report.subjects.size())) {
            std::fprintf(stderr, "jointkin: error: no subject succeeded; nothing was written\n");
            return kExitFailed;
        }
        if (!o.quiet)
            std::printf("wrote %s: %d of %zu subjects, %ld frames in %.2f s\n",
                        setup.outputPath.c_str(), static_cast<int>(report.subjects.size()) - failed,
                        report.subjects.size(), report.frames, report.seconds);
        return failed > 0 ? kExitPartial : kExitOk;
    } catch (const Error& e) {
        std::fprintf(stderr, "jointkin: error: %s\n", e.what());
        return kExitFailed;
    }
}

}  // namespace jointkin::cli
