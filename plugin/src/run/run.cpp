// Running a setup, subject by subject.
#include "jointkin/run.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/signal.h"
#include "jointkin/trial_checks.h"
#include "jointkin/trial_io.h"

namespace jointkin {
namespace {

/// Markers of a static trial moving more than this are reported.
constexpr double kStaticSpreadWarning_m = 0.005;

std::string formatMillimetres(double metres) {
    std::ostringstream out;
    out.precision(3);
    out << metres * 1000 << " mm";
    return out.str();
}

// Processing notes of one trial, as numeric attributes.
std::vector<std::pair<std::string, double>> processTrial(const Setup& setup, MarkerTrial& trial,
                                                         const RunCallbacks& callbacks) {
    std::vector<std::pair<std::string, double>> notes;
    const ProcessingSpec& p = setup.processing;
    if (p.gapFillMaxFrames > 0) {
        const MarkerGapFill total = fillGaps(trial, p.gapFillMaxFrames).calcTotal();
        notes.insert(notes.end(),
                     {{"gap_fill_max_frames", static_cast<double>(p.gapFillMaxFrames)},
                      {"gap_fill_frames_filled", static_cast<double>(total.framesFilled)},
                      {"gap_fill_frames_left", static_cast<double>(total.framesLeft)}});
    }
    if (p.lowpassCutoff_hz > 0 && trial.frameCount() > 1) {
        const double rate = calcTrialSummary(trial).rate_hz;
        const LowpassReport report =
            calcButterworthLowpass(trial, p.lowpassCutoff_hz, p.lowpassOrder, rate);
        const MarkerLowpass total = report.calcTotal();
        if (total.framesUnfiltered > 0 && callbacks.warn)
            callbacks.warn(trial.sourceFile + ": " + std::to_string(total.framesUnfiltered) +
                           " valid frames lie in runs too short to filter and are left unfiltered");
        notes.insert(notes.end(),
                     {{"lowpass_cutoff_hz", p.lowpassCutoff_hz},
                      {"lowpass_order", static_cast<double>(p.lowpassOrder)},
                      {"lowpass_rate_hz", rate},
                      {"lowpass_frames_unfiltered", static_cast<double>(total.framesUnfiltered)}});
    }
    return notes;
}

// Checksums of a subject's files, on the second core while the first reads.
std::future<std::vector<std::string>> startChecksums(const SubjectSpec& subject) {
    std::vector<std::string> paths = {subject.staticPath};
    for (const TrialSpec& t : subject.trials) paths.push_back(t.path);
    return std::async(std::launch::async, [paths] {
        std::vector<std::string> digests;
        for (const std::string& path : paths) {
            try {
                digests.push_back(calcFileSha256(path));
            } catch (const Error&) {
                digests.push_back("");  // the reader reports the unreadable file
            }
        }
        return digests;
    });
}

}  // namespace

int RunReport::countFailed() const {
    int failed = 0;
    for (const SubjectOutcome& s : subjects) failed += s.ok ? 0 : 1;
    return failed;
}

MarkerTrial readSetupTrial(const Setup& setup, const SubjectSpec& subject,
                           const std::string& path) {
    TrialReadOptions options;
    options.unit = setup.inputUnit;
    options.unitSource = setup.sourceFile.empty() ? "--units option" : "setup " + setup.sourceFile;
    MarkerTrial trial = readTrial(path, options);
    applyLabRotation(trial, setup.R_LabFile);
    applyMarkerMap(trial, setup.markerMap);
    applyMarkerMap(trial, subject.markerMap);
    return trial;
}

std::vector<const SubjectSpec*> selectShard(const Setup& setup, int index, int count) {
    std::vector<const SubjectSpec*> selected;
    for (size_t i = 0; i < setup.subjects.size(); ++i)
        if (static_cast<int>(i % static_cast<size_t>(count)) == index - 1)
            selected.push_back(&setup.subjects[i]);
    return selected;
}

namespace {

// One subject computed, with the trials its result points into.
struct SubjectWork {
    SubjectResult result;
    MarkerTrial staticTrial;
    std::deque<MarkerTrial> trials;  // stable addresses
    std::string error;
    long frames = 0;
};

std::unique_ptr<SubjectWork> computeSubject(const Setup& setup, const SubjectSpec& spec,
                                            const RunCallbacks& callbacks, bool reportFrames) {
    auto work = std::make_unique<SubjectWork>();
    SubjectResult& subject = work->result;
    subject.id = spec.id;
    subject.side = spec.side;
    try {
        std::future<std::vector<std::string>> checksums = startChecksums(spec);
        work->staticTrial = readSetupTrial(setup, spec, spec.staticPath);
        const Model& model = setup.modelFor(spec);
        checkLengthPlausibility(model, work->staticTrial);
        if (callbacks.warn && work->staticTrial.frameCount() > 1)
            for (const MarkerSpread& s : calcStaticSpread(work->staticTrial))
                if (s.max_m > kStaticSpreadWarning_m)
                    callbacks.warn(spec.staticPath + ": marker '" + s.label + "' moves up to " +
                                   formatMillimetres(s.max_m) + " (RMS " +
                                   formatMillimetres(s.rms_m) + ") during the static trial");
        subject.staticMarkers = &work->staticTrial;
        subject.calibration = calcCalibration(model, work->staticTrial);
        for (const TrialSpec& t : spec.trials) {
            MarkerTrial& markers = work->trials.emplace_back(readSetupTrial(setup, spec, t.path));
            TrialResult trial;
            trial.name = t.name;
            trial.processing = processTrial(setup, markers, callbacks);
            trial.markers = &markers;
            trial.kinematics = calcTrialKinematics(
                model, subject.calibration, markers, [&](long done, long total) {
                    if (reportFrames && callbacks.progress)
                        callbacks.progress(spec.id, t.name, done, total);
                });
            work->frames += markers.frameCount();
            subject.trials.push_back(std::move(trial));
        }
        const std::vector<std::string> digests = checksums.get();
        subject.staticSource = {spec.staticPath, digests[0]};
        for (size_t t = 0; t < subject.trials.size(); ++t)
            subject.trials[t].source = {spec.trials[t].path, digests[1 + t]};
    } catch (const Error& e) {
        work->error = e.what();
    }
    return work;
}

// SHA-256 of each subject's model text, computed once per model.
class ModelDigests {
  public:
    explicit ModelDigests(const Setup& setup) : setup_(setup) {}
    const std::string& get(const SubjectSpec& subject) {
        const Model* model = &setup_.modelFor(subject);
        auto it = digests_.find(model);
        if (it == digests_.end()) it = digests_.emplace(model, calcSha256(model->sourceText)).first;
        return it->second;
    }

  private:
    const Setup& setup_;
    std::map<const Model*, std::string> digests_;
};

// Subjects already finished by an earlier run with the same model and the
// same input files (by SHA-256): id -> file holding them.
std::map<std::string, std::string> findFinishedSubjects(const Setup& setup,
                                                        const std::string& partsDir,
                                                        ModelDigests& modelDigests,
                                                        const RunCallbacks& callbacks) {
    std::map<std::string, const SubjectSpec*> specs;
    for (const SubjectSpec& s : setup.subjects) specs[s.id] = &s;
    std::map<std::string, std::string> digests;  // path -> SHA-256, computed once
    auto digestOf = [&](const std::string& path) -> const std::string& {
        auto it = digests.find(path);
        if (it == digests.end()) {
            std::string d;
            try {
                d = calcFileSha256(path);
            } catch (const Error&) {
            }
            it = digests.emplace(path, d).first;
        }
        return it->second;
    };
    auto sameInputs = [&](const ResultFileInfo::Subject& done, const SubjectSpec& spec) {
        if (done.staticSha256.empty() || done.staticSha256 != digestOf(spec.staticPath))
            return false;
        if (done.trialSha256.size() != spec.trials.size()) return false;
        for (const TrialSpec& t : spec.trials) {
            bool match = false;
            for (const auto& [name, sha] : done.trialSha256)
                match = match || (name == t.name && sha == digestOf(t.path));
            if (!match) return false;
        }
        return true;
    };
    std::map<std::string, std::string> finished;
    auto take = [&](const std::string& file) {
        try {
            const ResultFileInfo info = readResultFileInfo(file);
            for (const ResultFileInfo::Subject& s : info.subjects) {
                const auto spec = specs.find(s.id);
                if (s.status != "ok" || spec == specs.end()) continue;
                if (s.modelSha256 != modelDigests.get(*spec->second)) {
                    if (callbacks.warn)
                        callbacks.warn(file + ": subject '" + s.id +
                                       "' was made with another model and is computed again");
                    continue;
                }
                if (sameInputs(s, *spec->second)) finished[s.id] = file;
            }
        } catch (const Error& e) {
            if (callbacks.warn) callbacks.warn(std::string("ignoring ") + e.what());
        }
    };
    if (std::filesystem::exists(setup.outputPath)) take(setup.outputPath);
    if (std::filesystem::is_directory(partsDir))
        for (const auto& entry : std::filesystem::directory_iterator(partsDir))
            if (entry.path().extension() == ".h5") take(entry.path().string());
    return finished;
}

}  // namespace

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

    const std::filesystem::path output(setup.outputPath);
    const std::filesystem::path folder = output.has_parent_path() ? output.parent_path() : ".";
    if (!std::filesystem::is_directory(folder))
        throw Error(ErrorContext{setup.outputPath, 0, "", -1},
                    "the output folder '" + folder.string() + "' does not exist");
    const std::string partsDir = setup.outputPath + ".parts";
    const std::map<std::string, std::string> finished =
        runOptions.redo ? std::map<std::string, std::string>()
                        : findFinishedSubjects(setup, partsDir, modelDigests, callbacks);
    std::filesystem::create_directories(partsDir);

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

    // Workers compute subjects; this thread alone writes HDF5, in the order the
    // results arrive. At most `jobs` results exist at once.
    const int jobs = std::max(1, std::min<int>(runOptions.jobs, static_cast<int>(todo.size())));
    std::mutex mutex;
    std::condition_variable changed;
    std::deque<std::pair<size_t, std::unique_ptr<SubjectWork>>> ready;
    size_t next = 0;
    int inFlight = 0;
    std::vector<std::thread> workers;
    for (int w = 0; w < jobs; ++w)
        workers.emplace_back([&] {
            for (;;) {
                size_t k;
                {
                    std::unique_lock<std::mutex> lock(mutex);
                    changed.wait(lock, [&] { return next >= todo.size() || inFlight < jobs; });
                    if (next >= todo.size()) return;
                    k = next++;
                    ++inFlight;
                }
                std::unique_ptr<SubjectWork> work =
                    computeSubject(setup, *todo[k], callbacks, jobs == 1);
                std::lock_guard<std::mutex> lock(mutex);
                ready.emplace_back(k, std::move(work));
                changed.notify_all();
            }
        });
    int done = static_cast<int>(subjects.size() - todo.size());
    for (size_t written = 0; written < todo.size(); ++written) {
        std::pair<size_t, std::unique_ptr<SubjectWork>> item;
        {
            std::unique_lock<std::mutex> lock(mutex);
            changed.wait(lock, [&] { return !ready.empty(); });
            item = std::move(ready.front());
            ready.pop_front();
        }
        SubjectWork& work = *item.second;
        const SubjectSpec& spec = *todo[item.first];
        const size_t i = todoIndex[item.first];
        const std::string part = partsDir + "/" + work.result.id + ".h5";
        SubjectOutcome& outcome = report.subjects[i];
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
        outcome.ok = work.error.empty();
        outcome.error = work.error;
        sources[i] = {work.result.id, part};
        report.frames += work.frames;
        if (outcome.ok && callbacks.subjectDone)
            callbacks.subjectDone(setup.modelFor(spec), work.result);
        item.second.reset();  // free the subject's memory before taking the next
        {
            std::lock_guard<std::mutex> lock(mutex);
            --inFlight;
            changed.notify_all();
        }
        ++done;
        if (callbacks.subjectsProgress)
            callbacks.subjectsProgress(done, static_cast<int>(subjects.size()), report.frames,
                                       elapsed());
    }
    for (std::thread& t : workers) t.join();

    // Assemble: every subject, failed ones included, in setup order. A run in
    // which no subject succeeded produced nothing worth a file.
    std::error_code ignored;
    if (report.countFailed() < static_cast<int>(report.subjects.size())) {
        const bool onePart = sources.size() == 1 && sources.front().file != setup.outputPath;
        if (onePart)  // already a complete file: no copy needed
            std::filesystem::rename(sources.front().file, setup.outputPath);
        else
            mergeResultFiles(sources, setup.outputPath, commandLine);
    }
    std::filesystem::remove_all(partsDir, ignored);
    report.seconds = elapsed();
    return report;
}

}  // namespace jointkin
