// Running a setup: the subjects of the shard, resumed (copied from an earlier
// file) or computed and streamed into the one output file.
#include "jointkin/run.h"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <thread>

#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "run/output_guard.h"
#include "run/resume.h"
#include "run/subject_pipeline.h"
#include "run/subject_scheduler.h"
#include "support/core_plan.h"
#include "support/output_lock.h"

namespace jointkin {
namespace {

const char* nameSignal(int signal) {
    return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace

int countUsableCores() {
    const size_t allowed = listAllowedCpus().size();
    return allowed > 0 ? static_cast<int>(allowed)
                       : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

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

namespace {

RunReport runSetupChecked(const Setup& setup, const std::string& commandLine,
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
    // The caller's CPUs back before the run reads them for its own plan.
    if (runOptions.trialAhead) runOptions.trialAhead->releaseCaller();

    // 1. Where the output goes, checked before any work, and held against
    // other runs; then what an earlier run already finished: the output
    // itself, or the temporary file of a run that was killed.
    checkOutputPlace(setup, makeTemporaryPath(setup.outputPath),
                     OutputLock::makeLockPath(setup.outputPath));
    // Waiting is what --wait-lock asks; telling the user about it is what
    // callbacks.warn does, and --quiet leaves that out, not the wait.
    OutputLock::OnWait onWait;
    if (runOptions.waitForLock)
        onWait = [&callbacks](const std::string& message) {
            if (callbacks.warn) callbacks.warn(message);
        };
    const OutputLock lock(setup.outputPath, onWait, runOptions.stop);
    const std::vector<std::string> stale = findStalePartials(setup.outputPath);
    std::map<std::string, std::string> keys;
    for (const SubjectSpec& subject : setup.subjects)
        keys[subject.id] = makeResumeKey(setup, subject);
    const FinishedSubjects earlier =
        runOptions.redo ? FinishedSubjects()
                        : findFinishedSubjects(setup, stale, modelDigests, keys, callbacks,
                                               runOptions.trialAhead.get());
    const std::map<std::string, std::string>& finished = earlier.files;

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
            if (const auto it = earlier.notTaken.find(subjects[i]->id);
                it != earlier.notTaken.end())
                report.subjects[i].notResumedBecause = it->second;
            todo.push_back(subjects[i]);
            todoIndex.push_back(i);
        }
    }

    // Subjects on `jobs` workers, each trial's blocks on the threads left.
    const int cores = std::max(1, runOptions.threads);
    const int jobs = std::max(1, std::min<int>(runOptions.jobs > 0 ? runOptions.jobs : cores,
                                               static_cast<int>(todo.size())));
    StreamOptions stream;
    stream.threads = std::max(1, cores / jobs);
    // One subject at a time on several cores: its threads placed by the run
    // where the kernel would queue them behind each other (an empty plan
    // elsewhere). The subjects' thread runs on home(), this one beside it.
    const CorePlan corePlan = jobs == 1 ? CorePlan::make(stream.threads) : CorePlan();
    PlacedThread placed(corePlan);
    // With a core to spare, the first subject's first trial is hashed while
    // the output file is created and the subject calibrated: by the caller's
    // trial begun before the setup was read, when it is that one.
    std::shared_ptr<TrialOpenedAhead> ahead =
        todo.empty()
            ? nullptr
            : openTrialAhead(setup, *todo.front(), stream.threads, corePlan, runOptions.trialAhead);
    if (runOptions.trialAhead && ahead != runOptions.trialAhead)
        runOptions.trialAhead->stop.store(true);  // no subject needs it: its thread stops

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

    // 4. Subjects on `jobs` workers.
    std::vector<InputFile> modelSources;
    for (const SubjectSpec* spec : todo)
        modelSources.push_back({setup.modelFileFor(*spec), modelDigests.find(*spec)});
    // A write error of the output stops every subject: the disk is full or
    // gone, and the run ends with it (the previous output untouched).
    std::atomic<bool> outputFailed{false};
    std::string outputError;
    const auto shouldStop = [&] {
        return (runOptions.stop && runOptions.stop->load() != 0) || outputFailed.load();
    };
    {
        placed.moveTo(corePlan.home());  // the scheduler's worker starts here, on home()
        SubjectScheduler scheduler(todo.size(), jobs, [&](size_t k) {
            if (shouldStop()) {  // no new subject after a stop
                auto skipped = std::make_unique<SubjectWork>();
                skipped->interrupted = true;
                return skipped;
            }
            SubjectOutput output{file, modelSources[k], stream,   shouldStop, keys.at(todo[k]->id),
                                 {},   &outputFailed,   &corePlan};
            // With a second core, the subjects' HDF5 calls are made on this
            // run's thread (takeNext() below runs them) while the workers
            // compute; on one core the worker makes them.
            if (cores > 1)
                output.onRunThread = [&scheduler](std::function<void()> call) {
                    scheduler.runOnCaller(std::move(call));
                };
            std::unique_ptr<SubjectWork> work = computeSubject(
                setup, *todo[k], callbacks, jobs == 1, output, k == 0 ? std::move(ahead) : nullptr);
            if (work->outputFailed) outputFailed.store(true);
            return work;
        });
        // In a batch, this thread's HDF5 calls (about 1 ms a subject) then
        // run beside the next subjects' computing instead of taking turns
        // with it. One subject's few calls stay on home(): on the side they
        // took turns with the digest while the subject's first block waited
        // for its datasets (alternating runs, N=21: 76.7 against 73.9 ms).
        if (todo.size() > 1) placed.moveTo(corePlan.side(0));
        int done = static_cast<int>(subjects.size() - todo.size());
        for (size_t taken = 0; taken < todo.size(); ++taken) {
            auto [k, work] = scheduler.takeNext();
            const SubjectSpec& spec = *todo[k];
            SubjectOutcome& outcome = report.subjects[todoIndex[k]];
            if (work->outputFailed && outputError.empty()) outputError = work->error;
            if (work->interrupted || work->outputFailed) {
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
                    // The output itself failed: the run stops as on any write error.
                    if (e.where().file == setup.outputPath) {
                        outputFailed.store(true);
                        if (outputError.empty()) outputError = e.what();
                    }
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

    // 5. A failed write leaves nothing: the temporary file goes with `file`.
    // A stopped run publishes what it finished, marked as interrupted, for a
    // rerun to resume from; with nothing finished it writes nothing. A run in
    // which no subject succeeded produced nothing worth a file.
    if (!outputError.empty()) {
        const bool full = outputError.find("No space left on device") != std::string::npos;
        throw Error(ErrorContext{setup.outputPath, 0, "", -1},
                    std::string("could not write the result file") +
                        (full ? ": the disk is full; free some space or choose an output "
                                "elsewhere"
                              : "") +
                        ". Nothing was written (an earlier file there is kept). What failed: " +
                        outputError);
    }
    const int succeeded = static_cast<int>(report.subjects.size()) - report.countFailed();
    if (runOptions.stop && runOptions.stop->load() != 0) {
        report.interrupted = runOptions.stop->load();
        if (succeeded > 0) {
            file.markInterrupted(nameSignal(report.interrupted));
            file.commit();
            report.written = true;
        }
    } else if (succeeded > 0) {
        file.commit();
        report.written = true;
    }
    if (report.written)
        for (const std::string& partial : stale) {
            std::error_code
                error;  // a stale file left behind harms nothing: the next run looks again
            std::filesystem::remove(partial, error);
        }
    report.seconds = elapsed();
    return report;
}

}  // namespace

RunReport runSetup(const Setup& setup, const std::string& commandLine,
                   const RunCallbacks& callbacks, const RunOptions& runOptions) {
    try {
        return runSetupChecked(setup, commandLine, callbacks, runOptions);
    } catch (const std::filesystem::filesystem_error& e) {  // none expected: every call is checked
        throw Error(ErrorContext{setup.outputPath, 0, "", -1},
                    std::string("file system error: ") + e.code().message() + " (" + e.what() +
                        "); nothing was written: check the output folder");
    }
}

}  // namespace jointkin
