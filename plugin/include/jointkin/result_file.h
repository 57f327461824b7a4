// The HDF5 result file (layout: docs/hdf5-layout.md). Written to a temporary
// name and renamed on commit(), so a failed run never leaves a file that looks
// complete.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "jointkin/checksum.h"
#include "jointkin/kinematics.h"
#include "jointkin/kinematics_block.h"
#include "jointkin/model.h"
#include "jointkin/units.h"

namespace jointkin {

/// Version of the layout in docs/hdf5-layout.md, written as root attributes.
constexpr int kFormatVersionMajor = 1;
constexpr int kFormatVersionMinor = 3;

/// A file the run read, for provenance.
struct InputFile {
    std::string path;
    /// Hex digest of the bytes: SHA-256 for a model (it names the model under
    /// /provenance/models), ResultOptions::checksum for a trial file.
    std::string digest;
};

struct TrialResult {
    std::string name;  ///< group name under trials/
    InputFile source;
    /// What was done to the markers after import (gap filling, filtering),
    /// written as numeric attributes of the trial group.
    std::vector<std::pair<std::string, double>> processing;
    const MarkerTrial* markers = nullptr;  ///< time and the source unit
    /// The whole trial, for ResultFile::writeSubject(); empty when the trial
    /// was streamed into the file block by block (ResultFile::beginTrial()).
    TrialKinematics kinematics;
    TrialAngleSummary summary;  ///< valid frames, ranges and peaks, for reports
};

struct SubjectResult {
    std::string id;
    Side side = Side::None;  ///< the subject's side from the setup, if given
    InputFile staticSource;
    const MarkerTrial* staticMarkers = nullptr;
    Calibration calibration;
    std::vector<TrialResult> trials;
    /// What decides its numbers besides the model and the input files, one
    /// "name=value" line each (attribute resume_key; see run/resume.h).
    std::string resumeKey;
};

struct ResultOptions {
    AngleUnit angleUnit = AngleUnit::Degree;
    bool writePoses = false;  ///< per-frame X_GcsAcs of each segment (opt-in)
    /// Deflate level 1-9 of the per-frame datasets (with the shuffle filter),
    /// 0 for none. None by default: angles are doubles that deflate shrinks
    /// little (about 10-20 %) at a large cost in run time.
    int gzip = 0;
    /// The digest of each input file: attributes static_<kind>, source_<kind>.
    Checksum checksum = kDefaultChecksum;
    std::string commandLine;  ///< how the run was started
    std::string setupText;    ///< setup document text, if any
};

/// One dynamic trial being written block by block (ResultFile::beginTrial).
class TrialStream {
  public:
    virtual ~TrialStream() = default;
    /// Writes a finished block (finishKinematicsBlock): blocks must come in
    /// frame order, each `blockFrames` long (the last may be shorter).
    virtual void write(const KinematicsBlock& block) = 0;
};

/// The result file of a run. Every member may be called from several threads
/// at once (one lock inside), so subjects computed in parallel stream into the
/// one file.
class ResultFile {
  public:
    /// Creates `path`'s temporary sibling with the provenance of `model` (the
    /// file's first model). Throws Error naming the path.
    ResultFile(const std::string& path, const Model& model, const InputFile& modelSource,
               const ResultOptions& options);
    ~ResultFile();  ///< without commit(): removes the temporary file
    ResultFile(const ResultFile&) = delete;
    ResultFile& operator=(const ResultFile&) = delete;

    /// A whole computed subject (its trials' `kinematics`), with the file's
    /// first model: beginSubject(), a TrialStream per trial, finishSubject().
    void writeSubject(const SubjectResult& subject);

    /// Starts subject `subject` (computed with `model`): its group with
    /// status = "incomplete", its calibration and static posture, and the
    /// model's text under /provenance/models. Its trials follow with
    /// beginTrial(), then finishSubject() or discardSubject().
    void beginSubject(const SubjectResult& subject, const Model& model,
                      const InputFile& modelSource);
    /// The group and datasets of `trial` (its name, source, processing and
    /// markers; `trial.kinematics` is not read) for blocks of `blockFrames`.
    std::unique_ptr<TrialStream> beginTrial(const std::string& subject, const TrialResult& trial,
                                            long blockFrames);
    /// Writes the digests (ResultOptions::checksum) of the subject's static
    /// and trial files (trials in beginTrial() order), marks it done (status =
    /// "ok"). Its data are flushed to disk first, so a file never says "ok"
    /// of a subject whose data are not on disk; the status itself reaches the
    /// disk with the next subject or at commit().
    void finishSubject(const std::string& subject, const std::string& staticDigest,
                       const std::vector<std::string>& trialDigests);
    /// Removes a subject begun but not finished (its trial streams closed).
    void discardSubject(const std::string& subject);
    /// A subject that could not be processed: its group holds only
    /// status = "failed" and the error message.
    void writeFailedSubject(const std::string& id, const std::string& error);
    /// Copies subject `id` and its model text from an earlier result file
    /// (a resumed subject).
    void copySubject(const std::string& file, const std::string& id);
    /// Marks the file as the result of a run stopped by `signalName` (root
    /// attribute interrupted): it holds the subjects finished until then, and
    /// a rerun computes the others.
    void markInterrupted(const std::string& signalName);
    /// Closes the file and renames it to its final path.
    void commit();

    struct Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

/// What a result file holds: for resuming runs and merging shards.
struct ResultFileInfo {
    struct Subject {
        std::string id;
        std::string status;  ///< "ok" or "failed"
        /// Which digest the file holds for the inputs (static_sha256 or
        /// static_xxh3) and the digests: of the static trial file ("" if
        /// failed) and of each trial.
        Checksum checksum = Checksum::Sha256;
        std::string staticDigest;
        /// Of the subject's model text; files of layout 1.0 carry only the
        /// file's model, which is taken for every subject.
        std::string modelSha256;
        std::vector<std::pair<std::string, std::string>> trialDigests;  ///< trial name, digest
        std::string resumeKey;  ///< attribute resume_key; "" in files of layout < 1.3
    };
    std::string modelSha256;  ///< /provenance: the model of the file's first subject
    std::string angleUnit;
    /// Root attribute interrupted: the signal that stopped the run that wrote
    /// the file ("SIGINT", "SIGTERM"), "" for a run that finished.
    std::string interrupted;
    std::vector<Subject> subjects;
};

/// The temporary name a result file is written under until it is complete:
/// `output.partial-<pid>` of this process.
std::string makeTemporaryPath(const std::string& output);

/// Reads the root and subject list of a jointkin result file; Error naming the
/// file if it is not one (or of another major version).
ResultFileInfo readResultFileInfo(const std::string& path);

/// One subject to take into a merged file: its group in `file`, or, where
/// `file` is empty (no file holds it: a shard that crashed), a failed subject
/// whose error is `missing`.
struct SubjectSource {
    std::string id;
    std::string file;
    std::string missing;
};

/// Writes `output` (temporary name, renamed at the end) with the provenance of
/// the first source file, the given subjects copied from their files, in
/// order, and each subject's model under /provenance/models. All sources must
/// share the angle unit; a subject listed twice is an Error naming both files.
/// Each source file is opened once, however many subjects it gives.
void mergeResultFiles(const std::vector<SubjectSource>& subjects, const std::string& output,
                      const std::string& commandLine);

}  // namespace jointkin
