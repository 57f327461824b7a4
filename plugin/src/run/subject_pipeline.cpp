// One subject's work, from its trial files to its SubjectResult.
#include "run/subject_pipeline.h"

#include <algorithm>
#include <filesystem>
#include <future>
#include <sstream>
#include <system_error>
#include <vector>

#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/mat_mapped_trial.h"
#include "jointkin/result_file.h"
#include "jointkin/static_checks.h"
#include "jointkin/trial_io.h"
#include "jointkin/trial_summary.h"

namespace jointkin {
namespace {

// Thrown out of a trial's stream when the run is stopped.
struct Interrupted {};

/// Trials shorter than this use no thread but the subject's: their cluster
/// check (64 sampled frames) and their blocks take less time than starting a
/// thread, whose buffers are new memory too. A batch of 10 k-frame trials
/// started two threads per subject: 404 against 373 ms for 100 subjects on
/// --jobs 1 without them (alternating runs, December 2026).
constexpr long kSideCheckFrames = 1 << 16;

/// Markers of a static trial moving more than this are reported.
constexpr double kStaticSpreadWarning_m = 0.005;

std::string formatMillimetres(double metres) {
    std::ostringstream out;
    out.precision(3);
    out << metres * 1000 << " mm";
    return out.str();
}

// The digest of an input file for its subject's record, or "" when it cannot
// be read (the reader reports that).
std::string digestOrEmpty(const std::string& path, Checksum checksum) {
    try {
        return path.empty() ? "" : calcFileDigest(path, checksum);
    } catch (const Error&) {
        return "";
    }
}

// Where computeSubject() sends a subject's calls to the file: straight to
// it, or through SubjectOutput::onRunThread. There the subject is begun with
// its first trial (one wait instead of two); the trial's datasets are closed,
// and the subject finished or removed, without waiting: a failure of those
// becomes the subject's error on the run's thread, before the run takes the
// subject's result (SubjectScheduler::takeNext runs the calls posted before
// it). What those calls use outlives computeSubject(): the file and the model
// are the run's, the SubjectWork is kept until the run has taken it.
class SubjectSink {
  public:
    SubjectSink(const SubjectOutput& output, SubjectWork& work, const std::string& outputPath)
        : output_(output), shared_(std::make_shared<Shared>()) {
        shared_->file = &output.file;
        shared_->work = &work;
        shared_->modelSource = output.modelSource;
        shared_->outputPath = outputPath;
        shared_->runFailed = output.outputFailed;
    }

    void beginSubject(const Model& model) {
        shared_->model = &model;
        if (!output_.onRunThread) shared_->beginInFile();  // else with the first trial
    }

    /// The stream of the trial just added to the result. Through
    /// onRunThread the trial is begun without waiting: the stream waits for
    /// it at its first block (or endTrial()), so the first block is computed
    /// while the datasets are made.
    TrialStream& beginTrial() {
        Shared& s = *shared_;
        const TrialResult& trial = s.work->result.trials.back();
        if (!output_.onRunThread) {
            s.beginInFile();
            stream_ = s.file->beginTrial(s.work->result.id, trial, output_.stream.blockFrames);
            return *stream_;
        }
        auto pending = std::make_shared<PendingStream>();
        pending->begun = pending->done.get_future().share();
        output_.onRunThread(
            [s = shared_, pending, &trial, blockFrames = output_.stream.blockFrames] {
                try {
                    s->beginInFile();
                    pending->stream = s->file->beginTrial(s->work->result.id, trial, blockFrames);
                    pending->done.set_value();
                } catch (...) {
                    pending->done.set_exception(std::current_exception());
                }
            });
        pending_ = pending;
        stream_ = std::make_unique<WaitingStream>(pending);
        return *stream_;
    }

    /// Waits until the trial begun last has been begun (or failed to), when
    /// it was begun on the run's thread.
    void waitForTrial() const noexcept {
        if (pending_) pending_->begun.wait();
    }

    /// Through onRunThread: rethrows a failure to begin the trial, and closes
    /// its datasets on the run's thread.
    void endTrial() {
        stream_.reset();
        if (!pending_) return;
        const std::shared_ptr<PendingStream> pending = std::move(pending_);
        pending->begun.get();
        output_.onRunThread([pending] { pending->stream.reset(); });
    }

    void finishSubject(const std::string& staticDigest, std::vector<std::string> trialDigests) {
        if (!output_.onRunThread) {
            shared_->file->finishSubject(shared_->work->result.id, staticDigest, trialDigests);
            return;
        }
        output_.onRunThread([s = shared_, staticDigest, digests = std::move(trialDigests)] {
            try {
                s->beginInFile();  // a subject without trials is begun here
                s->file->finishSubject(s->work->result.id, staticDigest, digests);
            } catch (const Error& e) {
                s->fail(e.what(), e.where().file == s->outputPath);
            } catch (const std::exception& e) {
                s->fail(std::string("cannot finish the subject in the output file: ") + e.what(),
                        true);
            }
        });
    }

    /// Removes what is in the file of the subject.
    void discardSubject() {
        stream_.reset();
        if (!output_.onRunThread) {
            shared_->discardInFile();
            return;
        }
        output_.onRunThread([s = shared_, pending = std::move(pending_)] {
            if (pending) pending->stream.reset();
            s->discardInFile();
        });
    }

  private:
    // A trial begun on the run's thread: its stream once it is made.
    struct PendingStream {
        std::promise<void> done;
        std::shared_future<void> begun;
        std::unique_ptr<TrialStream> stream;  // made, and closed, on the run's thread
    };
    // The subject's side of a PendingStream: waits for the trial to be begun,
    // then writes into its stream (rows only: no HDF5 call when uncompressed).
    class WaitingStream final : public TrialStream {
      public:
        explicit WaitingStream(std::shared_ptr<PendingStream> pending)
            : pending_(std::move(pending)) {}
        void write(const KinematicsBlock& block) override {
            pending_->begun.get();
            pending_->stream->write(block);
        }

      private:
        std::shared_ptr<PendingStream> pending_;
    };

    struct Shared {
        ResultFile* file = nullptr;
        SubjectWork* work = nullptr;
        const Model* model = nullptr;
        InputFile modelSource;
        std::string outputPath;
        std::atomic<bool>* runFailed = nullptr;  // SubjectOutput::outputFailed
        bool begun = false;                      // in the file

        void beginInFile() {
            if (begun) return;
            file->beginSubject(work->result, *model, modelSource);
            begun = true;
        }
        void discardInFile() noexcept {
            if (!begun) return;
            try {
                file->discardSubject(work->result.id);
            } catch (...) {  // the subject's own error is the one to report
            }
        }
        // On the run's thread: the subject failed to be written.
        void fail(const std::string& message, bool isOutputs) {
            work->error = message;
            if (isOutputs) {
                work->outputFailed = true;
                if (runFailed) *runFailed = true;
            }
            discardInFile();
        }
    };
    const SubjectOutput& output_;
    std::shared_ptr<Shared> shared_;
    std::unique_ptr<TrialStream> stream_;
    std::shared_ptr<PendingStream> pending_;  // through onRunThread
};

}  // namespace

ImportSpec makeImportSpec(const Setup& setup, const SubjectSpec& subject) {
    ImportSpec spec;
    spec.unit = setup.inputUnit;
    spec.unitSource = setup.sourceFile.empty() ? "--units option" : "setup " + setup.sourceFile;
    spec.R_LabFile = setup.R_LabFile;
    spec.markerMap = mergeMarkerMaps(setup.markerMap, subject.markerMap);
    spec.processing = setup.processing;
    spec.rate_hz = setup.inputRate_hz;
    spec.rateWhere = setup.inputRateWhere;
    return spec;
}

MarkerTrial readSetupTrial(const Setup& setup, const SubjectSpec& subject,
                           const std::string& path) {
    ImportSpec spec = makeImportSpec(setup, subject);
    spec.processing = {};
    return importTrial(path, spec, nullptr).trial;
}

TrialOpenedAhead::~TrialOpenedAhead() {
    stop.store(true);
    if (hashing.joinable()) hashing.join();
    releaseCaller();
}

void TrialOpenedAhead::startHashing(const CorePlan& cores) {
    std::promise<std::string> result;
    digest = result.get_future().share();
    hashing = std::thread([this, result = std::move(result)]() mutable {
        nameThisThread("jk-digest");
        try {
            result.set_value(file->calcDigest(checksum, &stop));
        } catch (...) {
            result.set_exception(std::current_exception());
        }
        const std::lock_guard<std::mutex> lock(placing_);
        ended_ = true;
    });
    place(cores);
}

void TrialOpenedAhead::holdCaller(const CorePlan& cores) {
    if (cores.empty()) return;
    cores.pinSelf(cores.home());
    callerPlan_ = cores;
    caller_ = std::this_thread::get_id();
}

void TrialOpenedAhead::releaseCaller() {
    if (callerPlan_.empty() || std::this_thread::get_id() != caller_) return;
    callerPlan_.pinSelf(-1);  // the mask it had
    callerPlan_ = CorePlan();
}

void TrialOpenedAhead::place(const CorePlan& cores) {
    const std::lock_guard<std::mutex> lock(placing_);
    if (!ended_) cores.pin(hashing.native_handle(), cores.side(0));
}

bool TrialOpenedAhead::isFor(const std::string& trialPath, Checksum kind) const {
    return trialPath == path && kind == checksum && !stop.load();
}

namespace {

// beginTrialAhead(), its thread placed on cores.side(0) as soon as it exists.
std::shared_ptr<TrialOpenedAhead> startTrialAhead(const std::string& path, Checksum checksum,
                                                  const CorePlan& cores) {
    // Read in place only without whole-trajectory steps: openTrialAhead()
    // takes this one only for a subject whose import has none. A small file
    // is read whole and hashed in less time than a thread takes to start.
    std::error_code error;
    if (!MappedMatTrial::readsInPlace(path, ImportSpec()) ||
        std::filesystem::file_size(path, error) < MappedFile::kReadWholeBytes || error)
        return nullptr;
    auto ahead = std::make_shared<TrialOpenedAhead>();
    ahead->path = path;
    ahead->checksum = checksum;
    try {
        ahead->file = MappedMatTrial::mapFile(path, ImportSpec());
    } catch (const Error&) {
        return nullptr;
    }
    if (!ahead->file || !ahead->file->isMapped()) return nullptr;
    try {
        ahead->startHashing(cores);
    } catch (const std::system_error&) {  // no thread to be had: the trial is hashed later
        return nullptr;
    }
    return ahead;
}

}  // namespace

std::shared_ptr<TrialOpenedAhead> beginTrialAhead(const std::string& path, Checksum checksum) {
    // Begun before the run makes its plan, the thread is placed by one of its
    // own, away from the caller's core: on a guest that lists no shared
    // cache the kernel queued it behind the caller, which was reading the
    // model, while the other core idled 4-10 ms (perf sched, two of three
    // runs). The caller is kept on its own core until the run begins: the
    // kernel once moved it onto the digest's, and the two took turns there
    // for 4 ms while the other core idled (one run in three).
    const CorePlan cores = CorePlan::make(2);
    std::shared_ptr<TrialOpenedAhead> ahead = startTrialAhead(path, checksum, cores);
    if (ahead) ahead->holdCaller(cores);
    return ahead;
}

std::shared_ptr<TrialOpenedAhead> openTrialAhead(const Setup& setup, const SubjectSpec& spec,
                                                 int threads, const CorePlan& cores,
                                                 const std::shared_ptr<TrialOpenedAhead>& early) {
    if (threads < 2 || spec.trials.empty()) return nullptr;
    const std::string& path = spec.trials.front().path;
    if (!MappedMatTrial::readsInPlace(path, makeImportSpec(setup, spec))) return nullptr;
    if (early && early->isFor(path, setup.checksum)) {
        early->place(cores);  // the run's side, now
        return early;
    }
    return startTrialAhead(path, setup.checksum, cores);
}

std::unique_ptr<SubjectWork> computeSubject(const Setup& setup, const SubjectSpec& spec,
                                            const RunCallbacks& callbacks, bool reportFrames,
                                            const SubjectOutput& output,
                                            std::shared_ptr<TrialOpenedAhead> ahead) {
    auto work = std::make_unique<SubjectWork>();
    SubjectResult& subject = work->result;
    subject.id = spec.id;
    subject.side = spec.side;
    subject.resumeKey = output.resumeKey;
    SubjectSink sink(output, *work, setup.outputPath);
    try {
        const Model& model = setup.modelFor(spec);
        subject.staticMarkers = &work->staticTrial;
        subject.staticSource.path = spec.staticPath;
        if (spec.staticPath.empty()) {
            // No static trial: the model needs none (the setup reader checked), and the
            // result file records an empty static_file with 0 frames.
            subject.calibration = makeCalibrationWithoutStatic(model);
        } else {
            // The static trial is averaged, not filtered.
            work->staticTrial = readSetupTrial(setup, spec, spec.staticPath);
            setStaticParameters(spec, work->staticTrial);
            checkLengthPlausibility(model, work->staticTrial);
            // Only markers the model reads: a full-body file has many it never uses.
            const std::vector<std::string> used = model.listStaticMarkers();
            if (callbacks.warn && work->staticTrial.frameCount() > 1)
                for (const MarkerSpread& s : calcStaticSpread(work->staticTrial))
                    if (s.max_m > kStaticSpreadWarning_m &&
                        std::find(used.begin(), used.end(), s.label) != used.end())
                        callbacks.warn(spec.staticPath + ": marker '" + s.label + "' moves up to " +
                                       formatMillimetres(s.max_m) + " (RMS " +
                                       formatMillimetres(s.rms_m) + ") during the static trial");
            subject.calibration = calcCalibration(model, work->staticTrial);
        }
        sink.beginSubject(model);
        ImportSpec importSpec = makeImportSpec(setup, spec);
        importSpec.readThreads = output.stream.threads;
        const std::string staticDigest = digestOrEmpty(spec.staticPath, setup.checksum);
        std::vector<std::string> trialDigests;
        // With a core to spare for this subject (`onTheSide`), the digest and
        // the cluster check of each trial run beside its reading and kernel.
        // With every core running a subject (--jobs = cores) threads of their
        // own would only queue behind the other subject, so they run in this
        // one.
        const bool onTheSide = output.stream.threads > 1;
        const CorePlan noPlan;
        const CorePlan& cores = output.cores ? *output.cores : noPlan;
        for (const TrialSpec& t : spec.trials) {
            // One trial's markers at a time: the next import reuses nothing of it.
            // An uncompressed v5 .mat imported without whole-trajectory steps
            // stays in the page cache, converted a tile at a time; any other
            // trial is read into memory.
            // The trial's digest, beside the rest (with a core to spare): from
            // the mapping when the trial is read in place, so its pages are
            // mapped once and no second read copies the file; hashing from
            // the start also overlaps the parsing of the file.
            const bool isAhead = ahead && &t == &spec.trials.front() && ahead->path == t.path;
            const std::shared_ptr<const MappedFile> file =
                isAhead ? ahead->file : MappedMatTrial::mapFile(t.path, importSpec);
            auto digest = [&t, &setup, file] {
                return file ? file->calcDigest(setup.checksum)
                            : digestOrEmpty(t.path, setup.checksum);
            };
            // A small file is already in memory (MappedFile reads it whole):
            // hashing it takes less time than starting a thread.
            std::shared_future<std::string> digestSide;
            if (isAhead)
                digestSide = ahead->digest;
            else if (onTheSide && (!file || file->isMapped()))
                digestSide = std::async(std::launch::async, [&cores, digest] {
                                 nameThisThread("jk-digest");
                                 cores.pinSelf(cores.side(0));
                                 return digest();
                             }).share();
            std::unique_ptr<MappedMatTrial> mapped = MappedMatTrial::open(t.path, importSpec, file);
            ImportedTrial imported;
            if (!mapped) {
                // Its reading threads start from this one and take its
                // mask: every CPU the run may use for them, home again after.
                PlacedThread widened(cores, cores.home());
                widened.moveTo(-1);
                imported = importTrial(t.path, importSpec, callbacks.warn);
            }
            const MarkerTrialColumns inMemory(imported.trial);
            const MarkerColumnsSource& markers =
                mapped ? static_cast<const MarkerColumnsSource&>(*mapped) : inMemory;
            // The unit check of the clusters reads 64 frames spread over the
            // trial; in a mapped file each faults pages of its own. Beside the
            // kernel too.
            auto checkClusters = [&] {
                if (!spec.staticPath.empty())  // a model without a static trial has no clusters
                    checkClusterDistances(model, work->staticTrial, markers);
            };
            std::future<void> clustersSide;
            if (onTheSide && markers.frameCount() >= kSideCheckFrames)
                clustersSide = std::async(std::launch::async, [&cores, &checkClusters] {
                    nameThisThread("jk-check");
                    cores.pinSelf(cores.side(0));
                    checkClusters();
                });
            else
                checkClusters();
            TrialResult& trial = subject.trials.emplace_back();
            trial.name = t.name;
            trial.source.path = t.path;
            trial.processing = std::move(imported.processing);
            trial.markers = &markers.getTrial();
            TrialStream& stream = sink.beginTrial();
            // A trial begun on the run's thread reads this trial's markers
            // (above): they must outlive that call, whatever happens below.
            struct WaitForBegin {
                SubjectSink& sink;
                ~WaitForBegin() { sink.waitForTrial(); }
            } waitForBegin{sink};
            StreamOptions streamOptions = output.stream;
            streamOptions.storePoses = setup.writePoses;
            // A short trial's blocks in this thread: a thread of their own
            // would start, and touch new buffers, for a millisecond of work.
            if (markers.frameCount() < kSideCheckFrames) streamOptions.threads = 1;
            // With the threads placed by the run, a block worker on the
            // digest's core starts once the digest is done: taking turns
            // with it there, its blocks came late, and this thread, which
            // hands blocks on in frame order, waited 6-8 ms of a 1 M-frame
            // run for them while its own core idled (docs/data-path.md,
            // "Eighth pass").
            if (!cores.empty()) {
                streamOptions.placeWorker = [&cores](std::thread& worker, int index) {
                    cores.pin(worker.native_handle(), cores.side(index));
                };
                if (digestSide.valid())
                    streamOptions.beforeFirstBlock = [&cores, digestSide](int index) {
                        if (cores.side(index) == cores.side(0)) digestSide.wait();
                    };
            }
            try {
                streamTrialKinematics(
                    model, subject.calibration, markers, streamOptions,
                    [&](const KinematicsBlock& block) {
                        if (output.shouldStop && output.shouldStop()) throw Interrupted{};
                        stream.write(block);
                        trial.summary.add(block);
                    },
                    [&](long done, long total) {
                        if (reportFrames && callbacks.progress)
                            callbacks.progress(spec.id, t.name, done, total);
                    });
            } catch (...) {
                // A failed cluster check is the error to report: it is the
                // cause, and it came first when the check ran first.
                if (clustersSide.valid()) clustersSide.get();
                throw;
            }
            if (clustersSide.valid()) clustersSide.get();
            sink.endTrial();
            trialDigests.push_back(digestSide.valid() ? digestSide.get() : digest());
            MarkerTrial& kept = work->trials.emplace_back();  // time and unit, for reports
            MarkerTrial done = mapped ? mapped->releaseTrial() : std::move(imported.trial);
            kept.sourceFile = done.sourceFile;
            kept.fileUnit = done.fileUnit;
            // A mapped file's time column stays where it is (its pages and
            // the descriptor are all it holds).
            kept.time_s = std::move(done.time_s);
            trial.markers = &kept;
            work->frames += static_cast<long>(kept.time_s.size());
        }
        sink.finishSubject(staticDigest, std::move(trialDigests));
    } catch (const Interrupted&) {
        work->interrupted = true;
        sink.discardSubject();
    } catch (const Error& e) {
        work->error = e.what();
        work->outputFailed = e.where().file == setup.outputPath;
        sink.discardSubject();
    }
    return work;
}

}  // namespace jointkin
