// Running a setup: the subjects of the shard, resumed or computed, each
// written as a part file, then merged into the output.
#include "jointkin/run.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

#include "jointkin/error.h"
#include "run/resume.h"
#include "run/subject_pipeline.h"
#include "run/subject_scheduler.h"

namespace jointkin {
namespace {

// The output folder must exist before hours of work go into it.
void checkOutputFolder(const Setup& setup) {
    const std::filesystem::path output(setup.outputPath);
    const std::filesystem::path folder = output.has_parent_path() ? output.parent_path() : ".";
    if (!std::filesystem::is_directory(folder))
        throw Error(ErrorContext{setup.outputPath, 0, "", -1},
                    "the output folder '" + folder.string() + "' does not exist");
}

// Writes one computed subject as a complete result file `part` (a failed one
// with its error); a write error turns into the subject's error.
void writeSubjectPart(const Setup& setup, const SubjectSpec& spec, const std::string& part,
                      const ResultOptions& options, ModelDigests& modelDigests, SubjectWork& work) {
    try {
        ResultFile file(part, setup.modelFor(spec),
                        {setup.modelFileFor(spec), modelDigests.get(spec)}, options);
        if (work.error.empty())
            file.writeSubject(work.result);
        else
            file.writeFailedSubject(work.result.id, work.error);
        file.commit();
    } catch (const Error& e) {
        work.error = e.what();
    }
}

// Every subject, failed ones included, in setup order, into the output. A
// run in which no subject succeeded produced nothing worth a file.
void assembleOutput(const Setup& setup, const RunReport& report,
                    const std::vector<SubjectSource>& sources, const std::string& commandLine) {
    if (report.countFailed() == static_cast<int>(report.subjects.size())) return;
    const bool onePart = sources.size() == 1 && sources.front().file != setup.outputPath;
    if (onePart)  // already a complete file: no copy needed
        std::filesystem::rename(sources.front().file, setup.outputPath);
    else
        mergeResultFiles(sources, setup.outputPath, commandLine);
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
    options.commandLine = commandLine;
    options.setupText = setup.sourceText;
    ModelDigests modelDigests(setup);

    // 1. Where the output goes, and what an earlier run already finished.
    checkOutputFolder(setup);
    const std::string partsDir = setup.outputPath + ".parts";
    const std::map<std::string, std::string> finished =
        runOptions.redo ? std::map<std::string, std::string>()
                        : findFinishedSubjects(setup, partsDir, modelDigests, callbacks);
    std::filesystem::create_directories(partsDir);

    // 2. This shard's subjects: resumed ones are done, the others to compute.
    const std::vector<const SubjectSpec*> subjects =
        selectShard(setup, runOptions.shardIndex, runOptions.shardCount);
    RunReport report;
    std::vector<SubjectSource> sources(subjects.size());
    std::vector<const SubjectSpec*> todo;
    std::vector<size_t> todoIndex;
    report.subjects.resize(subjects.size());
    for (size_t i = 0; i < subjects.size(); ++i) {
        report.subjects[i].id = subjects[i]->id;
        if (const auto it = finished.find(subjects[i]->id); it != finished.end()) {
            report.subjects[i].ok = report.subjects[i].resumed = true;
            sources[i] = {subjects[i]->id, it->second};
        } else {
            todo.push_back(subjects[i]);
            todoIndex.push_back(i);
        }
    }

    // 3. Compute on the workers; this thread alone writes HDF5, one part per
    // subject, in the order the results arrive.
    {
        const int jobs = std::max(1, std::min<int>(runOptions.jobs, static_cast<int>(todo.size())));
        SubjectScheduler scheduler(todo.size(), jobs, [&](size_t k) {
            return computeSubject(setup, *todo[k], callbacks, jobs == 1);
        });
        int done = static_cast<int>(subjects.size() - todo.size());
        for (size_t written = 0; written < todo.size(); ++written) {
            auto [k, work] = scheduler.takeNext();
            const SubjectSpec& spec = *todo[k];
            const size_t i = todoIndex[k];
            const std::string part = partsDir + "/" + work->result.id + ".h5";
            writeSubjectPart(setup, spec, part, options, modelDigests, *work);
            SubjectOutcome& outcome = report.subjects[i];
            outcome.ok = work->error.empty();
            outcome.error = work->error;
            sources[i] = {work->result.id, part};
            report.frames += work->frames;
            if (outcome.ok && callbacks.subjectDone)
                callbacks.subjectDone(setup.modelFor(spec), work->result);
            work.reset();  // free the subject's memory before taking the next
            scheduler.release();
            ++done;
            if (callbacks.subjectsProgress)
                callbacks.subjectsProgress(done, static_cast<int>(subjects.size()), report.frames,
                                           elapsed());
        }
    }

    // 4. Assemble the output from the parts.
    assembleOutput(setup, report, sources, commandLine);
    std::error_code ignored;
    std::filesystem::remove_all(partsDir, ignored);
    report.seconds = elapsed();
    return report;
}

}  // namespace jointkin
