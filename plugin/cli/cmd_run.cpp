// jointkin run: the subjects of a setup document, or one subject from the
// command line.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "jointkin/model_xml.h"
#include "jointkin/run.h"
#include "jointkin/setup.h"
#include "run_report.h"

namespace jointkin::cli {
namespace {

struct CommandOptions {
    std::string setupFile;
    std::string model, staticTrial, out, subject = "subject01";
    std::vector<std::string> trials;
    std::optional<LengthUnit> unit;
    AngleUnit angleUnit = AngleUnit::Degree;
    std::optional<Checksum> checksum;  ///< --checksum; unset: the setup says
    std::optional<bool> writePoses;    ///< --poses / --no-poses; unset: the setup says
    bool quiet = false;
    RunOptions run;
};

const char* const kUsage =
    "jointkin run SETUP.xml [--out OUT.h5] [options]\n"
    "       jointkin run --model MODEL.xml [--static STATIC] --trial DYNAMIC [--trial DYNAMIC "
    "...]\n"
    "                    [--subject ID] --out OUT.h5 [options]";

std::string makeDescription() {
    return std::string(
               "The first form runs every subject of a setup document (jointkin print-xml\n"
               "JointkinSetup prints a template), the second one subject given here. Each\n"
               "subject's segments are calibrated on its static trial (several frames are\n"
               "averaged, ignoring missing samples; a model of tracked anatomical frames\n"
               "needs none), the joint angles of every frame of each\n"
               "dynamic trial computed, and all written to one HDF5 file (layout:\n"
               "docs/hdf5-layout.md). A trial is named by its name=, else by the {trial}\n"
               "of a <SubjectPattern> that finds its file, else by its file stem.\n\n") +
           describeTrialFormatsForHelp() + "\n";
}

// --jobs N with N >= 1.
int parseJobs(const std::string& text) {
    const std::optional<int> jobs = parseWholeNumber(text);
    if (!jobs || *jobs < 1) throw UsageError("--jobs '" + text + "' is not a positive number");
    return *jobs;
}

// --shard K/N with 1 <= K <= N into options.
void parseShard(const std::string& text, RunOptions& options) {
    const size_t slash = text.find('/');
    const std::optional<int> k = parseWholeNumber(text.substr(0, slash));
    const std::optional<int> n =
        slash == std::string::npos ? std::nullopt : parseWholeNumber(text.substr(slash + 1));
    if (!k || !n || *k < 1 || *k > *n)
        throw UsageError("--shard '" + text + "' is not K/N with 1 <= K <= N");
    options.shardIndex = *k;
    options.shardCount = *n;
}

// out.h5 -> out.shard-2-of-3.h5
std::string makeShardPath(const std::string& output, int index, int count) {
    std::filesystem::path path(output);
    const std::string extension = path.extension().string();
    path.replace_extension();
    return path.string() + ".shard-" + std::to_string(index) + "-of-" + std::to_string(count) +
           extension;
}

// What the parser cannot say alone: which form, and what each form needs.
void checkForm(const CommandOptions& o, const std::vector<CLI::Option*>& modelForm) {
    if (!o.setupFile.empty()) {
        for (const CLI::Option* option : modelForm)
            if (option->count() > 0)
                throw UsageError("give a setup file or " + option->get_name() +
                                 ", not both (the setup says it)");
        return;
    }
    if (o.model.empty()) throw UsageError("--model is required (or a setup file)");
    if (o.trials.empty()) throw UsageError("at least one --trial is required");
    if (o.out.empty()) throw UsageError("--out is required");
    if (o.subject.empty() || o.subject.find('/') != std::string::npos || o.subject[0] == '.')
        throw UsageError("--subject '" + o.subject + "' cannot be an HDF5 group name");
}

// The signal that asked the run to stop (SIGINT, SIGTERM), 0 until then.
std::atomic<int> gStop{0};

extern "C" void requestStop(int signal) {
    gStop.store(signal);
}

// Ctrl-C and SIGTERM stop the run at the next block instead of killing it;
// a second signal of the same kind kills it as usual.
void installStopHandlers() {
    struct sigaction action {};
    action.sa_handler = requestStop;
    action.sa_flags = SA_RESETHAND;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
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

// A setup equivalent to the command-line options: one subject.
Setup makeCommandLineSetup(const CommandOptions& o) {
    Setup setup;
    setup.model = readModelFile(o.model);
    setup.modelFile = o.model;
    const std::string need = setup.model.findStaticTrialNeed();
    if (o.staticTrial.empty() && !need.empty())
        throw UsageError("--static is required: the model needs a static trial (" + need + ")");
    setup.inputUnit = o.unit;
    setup.outputPath = o.out;
    setup.angleUnit = o.angleUnit;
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

// The warnings of the reader (deprecated spellings) of every model the setup uses, once each.
std::vector<std::string> listModelWarnings(const Setup& setup) {
    std::vector<const Model*> models = {&setup.model};
    for (const SubjectSpec& s : setup.subjects)
        if (s.model && std::find(models.begin(), models.end(), &s.model->model) == models.end())
            models.push_back(&s.model->model);
    std::vector<std::string> warnings;
    for (const Model* m : models)
        warnings.insert(warnings.end(), m->warnings.begin(), m->warnings.end());
    return warnings;
}

int run(const CommandOptions& o, const std::string& commandLine) {
    // The one subject's first trial is hashed from here on, beside the model's
    // reading and the output's lock, on the core the start leaves idle. The
    // run takes it if its setup asks for that checksum.
    std::shared_ptr<TrialOpenedAhead> ahead;
    if (o.setupFile.empty() && !o.trials.empty() && o.run.threads > 1)
        ahead = beginTrialAhead(o.trials.front(), o.checksum.value_or(kDefaultChecksum));
    Setup setup = o.setupFile.empty() ? makeCommandLineSetup(o) : readSetupFile(o.setupFile);
    if (!o.setupFile.empty() && !o.out.empty()) setup.outputPath = o.out;
    // A shard without --out writes a file that says which share it holds.
    if (!o.setupFile.empty() && o.out.empty() && o.run.shardCount > 1)
        setup.outputPath = makeShardPath(setup.outputPath, o.run.shardIndex, o.run.shardCount);
    if (o.writePoses) setup.writePoses = *o.writePoses;
    if (o.checksum) setup.checksum = *o.checksum;
    Progress progress(!o.quiet);
    RunCallbacks callbacks;
    callbacks.progress = [&](const std::string& subject, const std::string& trial, long done,
                             long total) { progress.show(subject + "/" + trial, done, total); };
    // --quiet keeps stderr to errors: no progress, summaries or warnings.
    if (!o.quiet)
        callbacks.warn = [](const std::string& message) {
            std::fprintf(stderr, "jointkin: warning: %s\n", message.c_str());
        };
    for (const std::string& warning : listModelWarnings(setup))
        if (callbacks.warn) callbacks.warn(warning);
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
    RunOptions options = o.run;
    options.stop = &gStop;
    options.trialAhead = std::move(ahead);
    installStopHandlers();
    const RunReport report = runSetup(setup, commandLine, callbacks, options);
    if (report.interrupted != 0) {
        int kept = 0;
        for (const SubjectOutcome& s : report.subjects) kept += s.ok ? 1 : 0;
        const char* by = report.interrupted == SIGINT ? "SIGINT (Ctrl-C)" : "SIGTERM";
        if (report.written)
            std::fprintf(stderr,
                         "\njointkin: stopped by %s; %s holds the %d finished subject(s) of %zu "
                         "and is marked as an interrupted run: run the same command again to "
                         "compute the rest\n",
                         by, setup.outputPath.c_str(), kept, report.subjects.size());
        else
            std::fprintf(stderr,
                         "\njointkin: stopped by %s before a subject was finished; "
                         "nothing was written\n",
                         by);
        return 128 + report.interrupted;
    }
    return reportRun(report, setup.outputPath, o.quiet);
}

}  // namespace

Command addRunCommand(CLI::App& app, const std::string& commandLine) {
    CLI::App* command = addCommand(app, "run",
                                   "calibrate on static trials, compute joint angles of dynamic\n"
                                   "trials into one HDF5 file",
                                   kUsage, makeDescription());
    const auto o = std::make_shared<CommandOptions>();
    command->add_option("SETUP.xml", o->setupFile, "a setup document");
    command
        ->add_option_function<std::string>(
            "-j,--jobs", [o](const std::string& text) { o->run.jobs = parseJobs(text); },
            "compute N subjects at once, all into the one output\n(default: one per core when "
            "there are that many)")
        ->type_name("N");
    command
        ->add_option_function<std::string>(
            "--threads",
            [o](const std::string& text) {
                const std::optional<int> n = parseWholeNumber(text);
                if (!n || *n < 1)
                    throw UsageError("--threads '" + text + "' is not a positive number");
                o->run.threads = *n;
            },
            "cores to use (default: all it may use): subjects in\nparallel, or the blocks of one "
            "trial")
        ->type_name("N");
    command->add_flag_callback(
        "--poses", [o] { o->writePoses = true; },
        "also write each segment's pose in every frame\n(X_GcsAcs; or <Output poses=\"true\">)");
    command
        ->add_option_function<std::string>(
            "--checksum",
            [o](const std::string& text) {
                o->checksum = parseChecksum(text);
                if (!o->checksum)
                    throw UsageError("--checksum '" + text + "' is not xxh3 or sha256");
            },
            "digest of each input file (default xxh3; sha256 for\ncryptographic provenance)")
        ->type_name("xxh3|sha256");
    command->add_flag_callback(
        "--no-poses", [o] { o->writePoses = false; }, "leave the poses out (the default)");
    command
        ->add_option_function<std::string>(
            "--shard", [o](const std::string& text) { parseShard(text, o->run); },
            "process share K of N of the subjects (merge the shard\nfiles with jointkin merge)")
        ->type_name("K/N");
    command
        ->add_option("--out", o->out,
                     "the HDF5 file to write (with a setup: instead of its\n<Output path>)")
        ->type_name("OUT.h5");
    command->add_flag("--redo", o->run.redo,
                      "recompute subjects an earlier or interrupted run\nfinished");
    command->add_flag("--wait-lock", o->run.waitForLock,
                      "when another run writes the same output, wait for it\n(default: refuse)");
    command->add_flag("-q,--quiet", o->quiet,
                      "errors only: no progress, summary or warnings\n(output levels: README)");

    command->option_defaults()->group("options of the --model form");
    std::vector<CLI::Option*> modelForm = {
        command->add_option("--model", o->model, "the model document")->type_name("MODEL.xml"),
        command
            ->add_option("--static", o->staticTrial,
                         "the static trial (not for a model that needs none)")
            ->type_name("STATIC"),
        command->add_option("--trial", o->trials, "a dynamic trial (repeatable)")
            ->type_name("DYNAMIC")
            ->allow_extra_args(false),
        command->add_option("--subject", o->subject, "subject group name (default subject01)")
            ->type_name("ID"),
        addLengthUnitOption(*command, o->unit,
                            "unit of files that do not declare one (a file that\n"
                            "declares a different unit is an error)"),
        command
            ->add_option_function<std::string>(
                "--angle-units",
                [o](const std::string& text) {
                    const std::optional<AngleUnit> unit = parseAngleUnit(text);
                    if (!unit) throw UsageError("--angle-units '" + text + "' is not deg or rad");
                    o->angleUnit = *unit;
                },
                "angle unit of the output (default deg)")
            ->type_name("deg|rad"),
    };
    command->callback([o, modelForm] { checkForm(*o, modelForm); });
    return {command, [o, commandLine] { return run(*o, commandLine); }};
}

}  // namespace jointkin::cli
