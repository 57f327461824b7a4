// Running a setup: every subject calibrated on its static trial, every trial
// computed and written to one HDF5 file. A subject that fails (bad file,
// missing marker) is recorded with its error and the others go on.
#pragma once

#include <algorithm>
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "jointkin/result_file.h"
#include "jointkin/setup.h"

namespace jointkin {

struct SubjectOutcome {
    std::string id;
    bool ok = false;
    bool resumed = false;  ///< taken from an earlier run, not recomputed
    std::string error;     ///< the Error's message when !ok
    /// Why an earlier run's finished subject was computed again ("angle
    /// units changed", "input files changed"); "" if there was none.
    std::string notResumedBecause;
};

struct RunReport {
    std::vector<SubjectOutcome> subjects;
    long frames = 0;  ///< dynamic frames computed
    double seconds = 0;
    /// The signal that stopped the run (RunOptions::stop), 0 if none. The
    /// subjects finished until then are in the output, marked interrupted
    /// (a rerun resumes from it), if there were any.
    int interrupted = 0;
    bool written = false;  ///< the output file was written
    int countFailed() const;
};

/// The CPUs the calling thread may run on: its affinity mask, which a Slurm
/// allocation, `taskset` or a container's cpuset sets (at least 1; the
/// machine's count where the mask cannot be read).
int countUsableCores();

struct TrialOpenedAhead;

/// Opens `path`, a dynamic trial, and begins its digest (`checksum`) on a
/// thread of its own, for runSetup() to take (RunOptions::trialAhead) when
/// that trial is the first of the first subject it computes, and the setup
/// asks for that checksum. `jointkin run --model ... --trial T` begins it
/// before it reads the model: the trial is then hashed while the model is
/// parsed and the output locked (docs/data-path.md, "Ninth pass"). On a
/// machine where the run places its threads (support/core_plan.h), the
/// digest's thread goes to another CPU than the caller's, and the caller is
/// kept on its own until runSetup() begins (or, unused, until it drops the
/// trial on the same thread). nullptr where a run would not take it: a file
/// not read in place (not a large .mat), or no thread to be had. Never
/// throws: the run reports what cannot be read.
std::shared_ptr<TrialOpenedAhead> beginTrialAhead(const std::string& path, Checksum checksum);

/// How to run: parallelism, a share of the subjects, resuming.
struct RunOptions {
    /// Subjects computed at once; 0: as many as `threads` when there are that
    /// many subjects. Every subject streams into the one output file.
    int jobs = 0;
    /// Cores the run uses: `jobs` subjects, each trial's blocks on
    /// threads / jobs threads. Default: countUsableCores() of the thread
    /// that makes the RunOptions, when it makes them (not the machine's
    /// count: on a Slurm node, the allocation's).
    int threads = countUsableCores();
    int shardIndex = 1;  ///< with shardCount: process subjects i with i % count == index - 1
    int shardCount = 1;
    bool redo = false;  ///< recompute subjects an earlier (interrupted) run finished
    /// When another process writes the same output (its lock file): wait for
    /// it, telling callbacks.warn, instead of refusing.
    bool waitForLock = false;
    /// Set to a signal number (from a signal handler) to stop the run: the
    /// trials being computed stop at their next block, their subjects are
    /// dropped, no new subject starts, and the finished subjects are written
    /// to the output marked interrupted (RunReport::interrupted), or nothing
    /// when none finished. nullptr: never stopped.
    const std::atomic<int>* stop = nullptr;
    /// beginTrialAhead()'s trial: taken, or its hash stopped once the run
    /// knows it needs it for no subject.
    std::shared_ptr<TrialOpenedAhead> trialAhead;
};

struct RunCallbacks {
    /// Frames done of a trial of a subject.
    std::function<void(const std::string& subject, const std::string& trial, long done, long total)>
        progress;
    /// A subject finished; `result` holds its calibration and trials, computed
    /// with `model` (the subject's own, Setup::modelFor()).
    std::function<void(const Model& model, const SubjectResult& result)> subjectDone;
    /// Something the user should know that does not stop the run.
    std::function<void(const std::string& message)> warn;
    /// After each subject: subjects finished of total, frames so far, seconds.
    std::function<void(int done, int total, long frames, double seconds)> subjectsProgress;
};

/// Runs `setup` into setup.outputPath. Throws Error for problems that stop the
/// whole run: an output that cannot be written (checked before any work:
/// docs/output-safety.md), another run holding its lock, a write error
/// (nothing written, an earlier output kept); subject problems are reported
/// in the RunReport and in the file. When every subject failed, no file is
/// written.
///
/// Every subject is streamed, block by block as it is computed, into one
/// temporary file `<output>.partial-<pid>`, renamed to the output at the end:
/// each byte is written once. A subject is marked done (and the file flushed)
/// only after all its data, so a killed run leaves a temporary file whose
/// finished subjects a rerun takes (copying them into its own file) instead
/// of recomputing them, when the model, every input file (by digest) and the
/// resume key (options and version, run/resume.h) are unchanged, unless
/// options.redo; so does an existing output. Memory is bounded by the
/// subjects in flight (jobs): one trial's markers and one block per thread
/// each. docs/architecture.md says more.
RunReport runSetup(const Setup& setup, const std::string& commandLine,
                   const RunCallbacks& callbacks, const RunOptions& options = {});

/// The subjects of `setup` in shard `index` of `count` (1-based): those at
/// positions i with i % count == index - 1, in setup order.
std::vector<const SubjectSpec*> selectShard(const Setup& setup, int index, int count);

/// How the trials of `subject` are imported (trial_import.h): the setup's
/// unit and lab axes, the setup's marker map then the subject's
/// (mergeMarkerMaps), and the setup's processing.
ImportSpec makeImportSpec(const Setup& setup, const SubjectSpec& subject);

/// Reads one trial file as the setup says: unit, lab axes and marker names,
/// without gap filling and filtering (as the static trial is read; runSetup
/// imports dynamic trials with makeImportSpec(), processing included).
MarkerTrial readSetupTrial(const Setup& setup, const SubjectSpec& subject, const std::string& path);

}  // namespace jointkin
