// Running a setup: the subjects of the shard, resumed (copied from an earlier
// file) or computed and streamed into the one output file.
#include "jointkin/run.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "run/resume.h"
#include "run/subject_pipeline.h"
#include "run/subject_scheduler.h"

namespace jointkin {
namespace {

// Refuses an output that is one of the run's inputs: the setup, a model, a
// static or dynamic trial of any subject, however the path is spelled (the
// same device and inode: "./a/../b.mat", a symlink, a hard link).
void checkOutputIsNoInput(const Setup& setup) {
    struct stat out {};
    if (::stat(setup.outputPath.c_str(), &out) != 0) return;  // a new file is no input
    auto check = [&](const std::string& input, const std::string& role) {
        struct stat in {};
        if (input.empty() || ::stat(input.c_str(), &in) != 0) return;
        if (in.st_dev == out.st_dev && in.st_ino == out.st_ino)
            throw Error(ErrorContext{setup.outputPath, 0, "", -1},
                        "the output is the same file as the " + role + " '" + input +
                            "'; nothing was written: choose another --out or <Output path>");
    };
    check(setup.sourceFile, "setup");
    check(setup.modelFile, "model");
    for (const SubjectSpec& subject : setup.subjects) {
        check(setup.modelFileFor(subject), "model of subject '" + subject.id + "'");
        check(subject.staticPath, "static trial of subject '" + subject.id + "'");
        for (const TrialSpec& trial : subject.trials)
            check(trial.path, "trial '" + trial.name + "' of subject '" + subject.id + "'");
    }
}

// The output folder, made if it is missing, before any work goes into it.
void makeOutputFolder(const Setup& setup) {
    const std::filesystem::path output(setup.outputPath);
    const std::filesystem::path folder = output.has_parent_path() ? output.parent_path() : ".";
    std::error_code error;
    if (std::filesystem::is_directory(folder, error)) return;
    std::filesystem::create_directories(folder, error);
    if (error || !std::filesystem::is_directory(folder))
        throw Error(ErrorContext{setup.outputPath, 0, "", -1},
                    "cannot create the output folder '" + folder.string() +
                        "': " + (error ? error.message() : "it is not a folder"));
}

}  // namespace

int RunReport::countFailed() const {
    int failed = 0;
    for (const SubjectOutcome& s : subjects) failed += s.ok ? 0 : 1;
    return failed;
}

std::vector<const SubjectSpec*> selectShard(const Setup& setup, int index, int count) {
    std::vector<const SubjectSpec*> selected;
    for (size_t i = 0; i < setup.subjects.size(); ++i)
        if (static_cast<int>(i % static_cast<size_t>(count)) == index - 1)
            selected.push_back(&setup.subjects[i]);
    return selected;
}

RunReport runSetup(const Setup& setup, const std::string& commandLine,
                   const RunCallbacks& callbacks, const RunOptions& runOptions) {
    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    ResultOptions options;
    options.angleUnit = setup.angleUnit;
    options.writePoses = setup.writePoses;
    options.gzip = setup.outputGzip;
    options.checksum = setup.checksum;
    options.commandLine = commandLine;
    options.setupText = setup.sourceText;
    ModelDigests modelDigests(setup);

    // 1. Where the output goes, and what an earlier run already finished:
    // the output itself, or the temporary file of a run that was killed.
    checkOutputIsNoInput(setup);
    makeOutputFolder(setup);
    const std::vector<std::string> stale = findStalePartials(setup.outputPath);
    const std::map<std::string, std::string> finished =
        runOptions.redo ? std::map<std::string, std::string>()
                        : findFinishedSubjects(setup, stale, modelDigests, callbacks);

    // 2. This shard's subjects: resumed ones are done, the others to compute.
    const std::vector<const SubjectSpec*> subjects =
        selectShard(setup, runOptions.shardIndex, runOptions.shardCount);
    RunReport report;
    std::vector<const SubjectSpec*> todo;
    std::vector<size_t> todoIndex;
    report.subjects.resize(subjects.size());
    for (size_t i = 0; i < subjects.size(); ++i) {
        report.subjects[i].id = subjects[i]->id;
        if (finished.count(subjects[i]->id)) {
            report.subjects[i].ok = report.subjects[i].resumed = true;
        } else {
            todo.push_back(subjects[i]);
            todoIndex.push_back(i);
        }
    }

    // 3. One output file, written once: resumed subjects are copied in, the
    // others streamed into it block by block as they are computed.
    const SubjectSpec* first = subjects.empty() ? nullptr : subjects.front();
    const Model& firstModel = first ? setup.modelFor(*first) : setup.model;
    ResultFile file(setup.outputPath, firstModel,
                    {first ? setup.modelFileFor(*first) : setup.modelFile,
                     first ? modelDigests.find(*first) : calcSha256(setup.model.sourceText)},
                    options);
    for (const SubjectSpec* spec : subjects)
        if (const auto it = finished.find(spec->id); it != finished.end())
            file.copySubject(it->second, spec->id);

    // 4. Subjects on `jobs` workers, each trial's blocks on the threads left.
    const int cores = std::max(1, runOptions.threads);
    const int jobs = std::max(1, std::min<int>(runOptions.jobs > 0 ? runOptions.jobs : cores,
                                               static_cast<int>(todo.size())));
    StreamOptions stream;
    stream.threads = std::max(1, cores / jobs);
    std::vector<InputFile> modelSources;
    for (const SubjectSpec* spec : todo)
        modelSources.push_back({setup.modelFileFor(*spec), modelDigests.find(*spec)});
    {
        const std::atomic<int>* stop = runOptions.stop;
        SubjectScheduler scheduler(todo.size(), jobs, [&](size_t k) {
            if (stop && stop->load() != 0) {  // no new subject after a stop
                auto skipped = std::make_unique<SubjectWork>();
                skipped->interrupted = true;
                return skipped;
            }
            return computeSubject(setup, *todo[k], callbacks, jobs == 1,
                                  {file, modelSources[k], stream, stop});
        });
        int done = static_cast<int>(subjects.size() - todo.size());
        for (size_t taken = 0; taken < todo.size(); ++taken) {
            auto [k, work] = scheduler.takeNext();
            const SubjectSpec& spec = *todo[k];
            SubjectOutcome& outcome = report.subjects[todoIndex[k]];
            if (work->interrupted) {
                outcome.error = "not computed: the run was stopped";
                work.reset();
                scheduler.release();
                continue;
            }
            if (!work->error.empty()) {
                try {
                    file.writeFailedSubject(spec.id, work->error);
                } catch (const Error& e) {
                    work->error +=
                        std::string(" (and its failure could not be written: ") + e.what() + ")";
                }
            }
            outcome.ok = work->error.empty();
            outcome.error = work->error;
            report.frames += work->frames;
            if (outcome.ok && callbacks.subjectDone)
                callbacks.subjectDone(setup.modelFor(spec), work->result);
            work.reset();
            scheduler.release();
            ++done;
            if (callbacks.subjectsProgress)
                callbacks.subjectsProgress(done, static_cast<int>(subjects.size()), report.frames,
                                           elapsed());
        }
    }

    // 5. A stopped run keeps what it finished for a resume; a run in which no
    // subject succeeded produced nothing worth a file.
    if (runOptions.stop && runOptions.stop->load() != 0) {
        report.interrupted = runOptions.stop->load();
        report.partialPath = file.abandon();
    } else if (report.countFailed() < static_cast<int>(report.subjects.size())) {
        file.commit();
        for (const std::string& partial : stale) std::filesystem::remove(partial);
    }
    report.seconds = elapsed();
    return report;
}

}  // namespace jointkin
