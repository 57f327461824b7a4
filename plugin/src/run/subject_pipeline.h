// One subject's work: read and check its static trial, calibrate, import
// and compute every trial, and checksum its files on the side.
#pragma once

#include <atomic>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "jointkin/kinematics_block.h"
#include "jointkin/result_file.h"
#include "jointkin/run.h"
#include "support/core_plan.h"

namespace jointkin {

// One subject computed, with the trials its result points into.
struct SubjectWork {
    SubjectResult result;
    MarkerTrial staticTrial;
    std::deque<MarkerTrial> trials;  // stable addresses
    std::string error;
    bool interrupted = false;  ///< stopped by RunOptions::stop; nothing of it kept
    /// `error` is the output file's: the run cannot go on. Atomic: a call
    /// made on the run's thread (SubjectOutput::onRunThread) may set it while
    /// the worker that computed the subject returns.
    std::atomic<bool> outputFailed{false};
    long frames = 0;
};

/// Where and how computeSubject() writes.
struct SubjectOutput {
    ResultFile& file;
    InputFile modelSource;             ///< the subject's model file and SHA-256
    StreamOptions stream;              ///< blocks and threads of each trial
    std::function<bool()> shouldStop;  ///< checked before each block: drop the subject
    std::string resumeKey;             ///< SubjectResult::resumeKey
    /// When set, every call of the subject to `file` (a subject begun, a
    /// trial begun and its datasets closed, the subject finished or removed)
    /// is made through this on the run's thread (SubjectScheduler::
    /// runOnCaller), without waiting; the blocks' rows are still written
    /// from the subject's thread. A
    /// batch's HDF5 calls (about 1 ms a small subject) then overlap the
    /// computing of the next subjects, with --jobs 1 too, and stay on one
    /// thread: subjects taking turns on the file's lock moved HDF5's state
    /// between the cores with each turn (docs/data-path.md, "Sixth pass").
    std::function<void(std::function<void()> call)> onRunThread;
    /// Set, with onRunThread, by a call there that fails on the output file,
    /// so that the run stops at once as when the worker fails on it.
    std::atomic<bool>* outputFailed = nullptr;
    /// The cores of the subject's threads (nullptr or empty: the kernel's
    /// choice). The subject's own thread is on home() already; its digests,
    /// cluster checks and block workers go to the side CPUs.
    const CorePlan* cores = nullptr;
};

class MappedFile;

/// A subject's first dynamic trial, opened and its digest begun on a thread
/// of its own (jk-digest) before it is needed: by the caller of runSetup()
/// before the setup is read (beginTrialAhead()), or by the run before it
/// creates its output file. Dropped, or once `stop` is set, its hash ends
/// within 128 KiB; the destructor waits for the thread.
struct TrialOpenedAhead {
    std::string path;
    Checksum checksum = kDefaultChecksum;
    std::shared_ptr<const MappedFile> file;  ///< MappedMatTrial::mapFile()'s
    std::shared_future<std::string> digest;  ///< "" when stopped first
    std::atomic<bool> stop{false};
    std::thread hashing;
    ~TrialOpenedAhead();
    /// Begins hashing `file` on `hashing`, placed on cores.side(0); throws
    /// std::system_error when no thread is to be had.
    void startHashing(const CorePlan& cores);
    /// Keeps the hashing thread to cores.side(0), if it is still running.
    /// (Its id would read 0 once it has ended, and the call would move the
    /// caller: the thread waits on `placing` before it ends.)
    void place(const CorePlan& cores);
    /// Whether `digest` can serve for `path` and `checksum`: not stopped.
    bool isFor(const std::string& path, Checksum checksum) const;
    /// Keeps the calling thread on cores.home() until releaseCaller().
    void holdCaller(const CorePlan& cores);
    /// Gives the thread that called holdCaller() back the CPUs it had
    /// (runSetup() does, first thing). Does nothing on another thread.
    void releaseCaller();

  private:
    std::mutex placing_;
    bool ended_ = false;   // under placing_
    CorePlan callerPlan_;  // holdCaller()'s, its caller kept on home()
    std::thread::id caller_;
};

/// `spec`'s first dynamic trial opened ahead, for a subject that has a core
/// to spare (`threads` > 1): its digest then runs while the run creates the
/// output file and the subject reads its static trial and calibrates,
/// instead of beside the blocks, where it took a core from them. `early`,
/// begun by the caller, is the one taken when it is that trial with the
/// setup's checksum; else a new one is begun. nullptr when there is no core
/// to spare, no trial, or the trial is not a large file read in place (a
/// small one is hashed in less time than a thread takes to start). Nothing
/// here throws: computeSubject() reports what cannot be opened.
/// With a non-empty `cores`, the digest runs on cores.side(0).
std::shared_ptr<TrialOpenedAhead> openTrialAhead(const Setup& setup, const SubjectSpec& spec,
                                                 int threads, const CorePlan& cores,
                                                 const std::shared_ptr<TrialOpenedAhead>& early);

/// Computes `spec` with its model (Setup::modelFor), streaming every trial
/// into `output.file` block by block as it is computed. A user error (or a
/// write error) is caught and kept in SubjectWork::error, and what was
/// written of the subject removed; the caller then records the failure. The
/// result holds the calibration and each trial's angle summary, not its
/// frames. `reportFrames`: pass frame progress to callbacks.progress.
std::unique_ptr<SubjectWork> computeSubject(const Setup& setup, const SubjectSpec& spec,
                                            const RunCallbacks& callbacks, bool reportFrames,
                                            const SubjectOutput& output,
                                            std::shared_ptr<TrialOpenedAhead> ahead = nullptr);

}  // namespace jointkin
