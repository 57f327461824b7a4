// Writing the HDF5 result file, layout docs/hdf5-layout.md. Reading its index
// is result_info.cpp, merging files result_merge.cpp.
#include "jointkin/result_file.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "jointkin/error.h"
#include "results/hdf5_util.h"
#include "results/partial_file.h"
#include "results/result_layout.h"
#include "support/numbers.h"

namespace jointkin {
namespace {

const char* const kSegmentFlagBits =
    "1: a cluster marker is missing (NaN); 2: cluster degenerate "
    "(coincident or collinear markers)";
const char* const kJointFlagBits =
    "1: proximal segment not built; 2: distal segment not built; "
    "4 << k: angle set k (attribute angle_sets) near gimbal lock";

// Row-major 4x4 [R p; 0 0 0 1] of each pose into `o` (16 doubles each). A
// pose that could not be built (NaN) is NaN in all 16 elements, so no part of
// it looks valid.
void packPoses(const SimTK::Transform* X, size_t n, double* o) {
    for (size_t f = 0; f < n; ++f, o += 16) {
        const SimTK::Mat33& R = X[f].R().asMat33();
        const SimTK::Vec3& p = X[f].p();
        if (std::isnan(p[0]) || std::isnan(R(0, 0))) {
            std::fill(o, o + 16, kNaN);
            continue;
        }
        for (int r = 0; r < 3; ++r) {
            o[4 * r] = R(r, 0);
            o[4 * r + 1] = R(r, 1);
            o[4 * r + 2] = R(r, 2);
            o[4 * r + 3] = p[r];
        }
        o[12] = o[13] = o[14] = 0;
        o[15] = 1;
    }
}

void writePose(const h5::Location& at, const std::string& name, const SimTK::Transform& X,
               const char* meaning) {
    double buffer[16];
    packPoses(&X, 1, buffer);
    h5::Handle set;
    h5::writeDoubles(at, name, {4, 4}, buffer, &set);
    h5::writeAttribute(set.get(), at, "units", std::string("m"));
    h5::writeAttribute(set.get(), at, "meaning", std::string(meaning));
}

// The joint and segment datasets of one trial, written block by block.
class TrialStreamImpl final : public TrialStream {
  public:
    /// `time_s`: the trial's `frames` times, read block by block as they are
    /// written (it must outlive the stream).
    TrialStreamImpl(ResultFile::Impl& file, const h5::Location& at, const Model& model,
                    const Calibration& calibration, const double* time_s, long frames,
                    long blockFrames);
    ~TrialStreamImpl() override;
    void write(const KinematicsBlock& block) override;

  private:
    ResultFile::Impl& file_;
    long frames_, blockFrames_;
    long next_ = 0;
    double scale_;
    bool poses_;
    const double* time_s_;
    h5::RowWriter time_;
    struct Segment {
        h5::RowWriter flags, residual, poses;
        bool fitted = false;
    };
    struct Joint {
        std::vector<h5::RowWriter> sets;
        h5::RowWriter valid, flags;
    };
    std::vector<Segment> segments_;
    std::vector<Joint> joints_;
    std::vector<h5::RowWriter> landmarks_;
    std::vector<double> doubles_;       // one block of a dataset, reused
    std::vector<unsigned char> bytes_;  // the same for uint8
};

}  // namespace

struct ResultFile::Impl {
    PartialFile file;  // first, so it is closed after the groups below
    ResultOptions options;
    h5::Handle subjectsGroup;
    h5::Location subjects;
    h5::Location models;
    h5::Handle modelsGroup;
    std::mutex mutex;
    int directFd = -1;                  // h5::findDirectDescriptor() of the file, found once
    const Model* firstModel = nullptr;  // the file's first model, for writeSubject()
    InputFile firstModelSource;
    /// The subjects begun and not yet finished: their model and calibration.
    struct Open {
        const Model* model;
        Calibration calibration;
        h5::Handle group, trials;
        h5::Location at, trialsAt;
        std::vector<std::string> trialNames;  // in beginTrial() order
    };
    std::map<std::string, std::unique_ptr<Open>> open;

    Impl(const std::string& path, const ResultOptions& o) : file(path), options(o) {}

    void writeAngleAttributes(hid_t set, const h5::Location& at, const JointDef& joint,
                              const AngleSetDef& def) const {
        const double scale = 1 / radiansPer(options.angleUnit);
        std::vector<std::string> columns, positive;
        std::vector<long> rotations;
        std::vector<double> signs, offsets;
        for (const AngleDef& a : def.angles) {
            columns.push_back(a.name);
            positive.push_back(a.positive);
            rotations.push_back(a.rotation + 1);
            signs.push_back(a.sign);
            offsets.push_back(a.offset_rad * scale);
        }
        h5::writeAttribute(set, at, "units", std::string(toString(options.angleUnit)));
        for (const auto& [name, value] : def.convention->describe())
            h5::writeAttribute(set, at, name, value);
        h5::writeAttribute(set, at, "columns", columns);
        h5::writeAttribute(set, at, "sequence_rotation", rotations);
        h5::writeAttribute(set, at, "signs", signs);
        h5::writeAttribute(set, at, "offsets", offsets);
        h5::writeAttribute(set, at, "positive", positive);
        h5::writeAttribute(set, at, "gimbal_margin", def.gimbalMargin_rad * scale);
        h5::writeAttribute(set, at, "continuous", std::string(def.continuous ? "true" : "false"));
        h5::writeAttribute(set, at, "side", std::string(toString(joint.side)));
    }

    // The joint group `joints/<joint>` under `parent` with its attributes.
    h5::Location makeJointGroup(const h5::Location& jointsAt, const Model& model,
                                const JointDef& joint, h5::Handle& keep) const {
        const h5::Location at = h5::makeChild(jointsAt, joint.name, keep);
        std::vector<std::string> setNames;
        for (const AngleSetDef& def : joint.angleSets) setNames.push_back(def.name);
        h5::writeAttribute(at.id, at, "proximal", model.segments[joint.proximal].name);
        h5::writeAttribute(at.id, at, "distal", model.segments[joint.distal].name);
        h5::writeAttribute(at.id, at, "side", std::string(toString(joint.side)));
        h5::writeAttribute(at.id, at, "angle_sets", setNames);
        return at;
    }

    void writeValidAttributes(hid_t valid, hid_t flags, const h5::Location& at) const {
        h5::writeAttribute(valid, at, "meaning",
                           std::string("1 where both segments were built and angles are finite"));
        h5::writeAttribute(flags, at, "flag_bits", std::string(kJointFlagBits));
    }

    // The static posture's joints: one frame each.
    void writeStaticJoints(const h5::Location& parent, const Model& model,
                           const std::vector<JointAngles>& joints) {
        h5::Handle keepJoints;
        const h5::Location jointsAt = h5::makeChild(parent, "joints", keepJoints);
        const double scale = 1 / radiansPer(options.angleUnit);
        for (size_t j = 0; j < model.joints.size(); ++j) {
            const JointDef& joint = model.joints[j];
            const JointAngles& angles = joints[j];
            h5::Handle keep;
            const h5::Location at = makeJointGroup(jointsAt, model, joint, keep);
            const size_t n = angles.flags.size();
            for (size_t k = 0; k < joint.angleSets.size(); ++k) {
                std::vector<double> scaled(angles.sets[k].data(), angles.sets[k].data() + 3 * n);
                for (double& v : scaled) v *= scale;
                h5::Handle set;
                h5::writeDoubles(at, joint.angleSets[k].name, {n, 3}, scaled.data(), &set);
                writeAngleAttributes(set.get(), at, joint, joint.angleSets[k]);
            }
            std::vector<unsigned char> valid(n);
            for (size_t f = 0; f < n; ++f) valid[f] = angles.isValid(static_cast<long>(f)) ? 1 : 0;
            h5::Handle validSet, flagSet;
            h5::writeBytes(at, "valid", n, valid.data(), &validSet);
            h5::writeBytes(at, "flags", n, angles.flags.data(), &flagSet);
            writeValidAttributes(validSet.get(), flagSet.get(), at);
        }
    }

    void addModel(const Model& model, const InputFile& source) {
        if (h5::hasLink(models, source.digest)) return;
        h5::Handle set;
        h5::writeStringDataset(models, source.digest, model.sourceText, &set);
        h5::writeAttribute(set.get(), models, "model_file", source.path);
    }

    Open& findOpen(const std::string& id) {
        const auto it = open.find(id);
        assert(it != open.end() && "subject not begun");
        return *it->second;
    }
};

namespace {

TrialStreamImpl::TrialStreamImpl(ResultFile::Impl& file, const h5::Location& at, const Model& model,
                                 const Calibration& calibration, const double* time_s, long frames,
                                 long blockFrames)
    : file_(file),
      frames_(frames),
      blockFrames_(blockFrames),
      scale_(1 / radiansPer(file.options.angleUnit)),
      poses_(file.options.writePoses),
      time_s_(time_s) {
    const auto n = static_cast<hsize_t>(frames);
    const auto chunk = static_cast<hsize_t>(blockFrames);
    const int gzip = file.options.gzip;
    const int directFd = file.directFd;
    // Written a block at a time with the angles: one whole write of a long
    // trial's time (8 MB a million frames) held up the start of its kernel.
    time_ = h5::RowWriter(at, "time", H5T_IEEE_F64LE, {n}, chunk, gzip, directFd);
    h5::writeAttribute(time_.get(), at, "units", std::string("s"));
    h5::Handle keepSegments;
    const h5::Location segmentsAt = h5::makeChild(at, "segments", keepSegments);
    segments_.resize(model.segments.size());
    for (size_t s = 0; s < model.segments.size(); ++s) {
        Segment& segment = segments_[s];
        h5::Handle keep;
        const h5::Location seg = h5::makeChild(segmentsAt, model.segments[s].name, keep);
        if (poses_) {
            segment.poses =
                h5::RowWriter(seg, "X_GcsAcs", H5T_IEEE_F64LE, {n, 4, 4}, chunk, gzip, directFd);
            h5::writeAttribute(segment.poses.get(), seg, "units", std::string("m"));
            h5::writeAttribute(segment.poses.get(), seg, "meaning",
                               std::string("anatomical frame in the lab per frame; the "
                                           "technical frame is X_GcsAcs * inv(X_LcsAcs)"));
        }
        segment.flags = h5::RowWriter(seg, "flags", H5T_STD_U8LE, {n}, chunk, gzip, directFd);
        h5::writeAttribute(segment.flags.get(), seg, "flag_bits", std::string(kSegmentFlagBits));
        // Only rules that fit a cluster have residuals; their static fit has one.
        segment.fitted = std::isfinite(calibration.segments[s].fitResidual_m);
        if (segment.fitted) {
            segment.residual =
                h5::RowWriter(seg, "fit_residual", H5T_IEEE_F64LE, {n}, chunk, gzip, directFd);
            h5::writeAttribute(segment.residual.get(), seg, "units", std::string("m"));
            h5::writeAttribute(segment.residual.get(), seg, "meaning",
                               std::string("RMS distance of the cluster markers from the fitted "
                                           "cluster; NaN where the frame is flagged"));
        }
    }
    if (!calibration.carriedLandmarks.empty()) {
        h5::Handle keepLandmarks;
        const h5::Location landmarksAt = h5::makeChild(at, "landmarks", keepLandmarks);
        for (const CarriedLandmark& l : calibration.carriedLandmarks) {
            h5::RowWriter& set = landmarks_.emplace_back(
                landmarksAt, model.landmarks[l.landmark].name, H5T_IEEE_F64LE,
                std::vector<hsize_t>{n, 3}, chunk, gzip, directFd);
            h5::writeAttribute(set.get(), landmarksAt, "units", std::string("m"));
            h5::writeAttribute(set.get(), landmarksAt, "carried_by",
                               model.segments[l.segment].name);
            h5::writeAttribute(set.get(), landmarksAt, "meaning",
                               std::string("landmark in the lab per frame, carried by its "
                                           "segment's cluster from the static trial; NaN where "
                                           "that segment is flagged"));
        }
    }
    h5::Handle keepJoints;
    const h5::Location jointsAt = h5::makeChild(at, "joints", keepJoints);
    joints_.resize(model.joints.size());
    for (size_t j = 0; j < model.joints.size(); ++j) {
        const JointDef& def = model.joints[j];
        h5::Handle keep;
        const h5::Location joint = file.makeJointGroup(jointsAt, model, def, keep);
        for (const AngleSetDef& set : def.angleSets) {
            h5::RowWriter& writer = joints_[j].sets.emplace_back(
                joint, set.name, H5T_IEEE_F64LE, std::vector<hsize_t>{n, 3}, chunk, gzip, directFd);
            file.writeAngleAttributes(writer.get(), joint, def, set);
        }
        joints_[j].valid = h5::RowWriter(joint, "valid", H5T_STD_U8LE, {n}, chunk, gzip, directFd);
        joints_[j].flags = h5::RowWriter(joint, "flags", H5T_STD_U8LE, {n}, chunk, gzip, directFd);
        file.writeValidAttributes(joints_[j].valid.get(), joints_[j].flags.get(), joint);
    }
}

TrialStreamImpl::~TrialStreamImpl() {
    // Closing the datasets is an HDF5 call like the writes: the library is
    // one global state (not thread-safe), so it takes the file's lock too.
    // Unlocked, a worker closing its trial raced the other subjects' writes.
    std::lock_guard<std::mutex> lock(file_.mutex);
    time_ = h5::RowWriter();
    segments_.clear();
    joints_.clear();
    landmarks_.clear();
}

void TrialStreamImpl::write(const KinematicsBlock& block) {
    assert(block.begin == next_ &&
           (block.count == blockFrames_ || block.begin + block.count == frames_) &&
           "blocks must come in order, one chunk each");
    const auto row = static_cast<hsize_t>(block.begin);
    const auto rows = static_cast<hsize_t>(block.count);
    const size_t n = static_cast<size_t>(block.count);
    // Packing and scaling run outside the file's lock. Rows of an
    // uncompressed dataset go to the file without HDF5, so without the lock
    // too; only compressed datasets' writes are serialised with the other
    // subjects' HDF5 calls.
    auto put = [&](h5::RowWriter& writer, const void* data) {
        if (writer.isLockFree()) return writer.write(row, rows, data);
        std::lock_guard<std::mutex> lock(file_.mutex);
        writer.write(row, rows, data);
    };
    put(time_, time_s_ + block.begin);
    for (size_t s = 0; s < segments_.size(); ++s) {
        const KinematicsBlock::Segment& from = block.segments[s];
        Segment& to = segments_[s];
        put(to.flags, from.flags.data());
        if (to.fitted) put(to.residual, from.fitResidual_m.data());
        if (poses_) {
            doubles_.resize(16 * n);
            packPoses(from.X_GcsAcs.data(), n, doubles_.data());
            put(to.poses, doubles_.data());
        }
    }
    for (size_t l = 0; l < landmarks_.size(); ++l) put(landmarks_[l], block.landmarks[l].data());
    for (size_t j = 0; j < joints_.size(); ++j) {
        const KinematicsBlock::Joint& from = block.joints[j];
        Joint& to = joints_[j];
        doubles_.resize(3 * n);
        for (size_t k = 0; k < to.sets.size(); ++k) {
            const double* clinical = from.sets[k].data();
            for (size_t i = 0; i < 3 * n; ++i) doubles_[i] = clinical[i] * scale_;
            put(to.sets[k], doubles_.data());
        }
        bytes_.resize(n);
        for (size_t f = 0; f < n; ++f) bytes_[f] = isJointValid(from.flags[f]) ? 1 : 0;
        put(to.valid, bytes_.data());
        put(to.flags, from.flags.data());
    }
    next_ += block.count;
}

// Hands the trial of a whole-trial result to `stream` in blocks of `size`.
void streamWholeTrial(const Model& model, const TrialKinematics& k, long frames, long size,
                      TrialStream& stream) {
    KinematicsBlock block;
    block.segments.resize(k.segments.size());
    block.joints.resize(k.joints.size());
    block.landmarks.resize(k.landmarks.size());
    for (long begin = 0; begin < frames; begin += size) {
        const long count = std::min(size, frames - begin);
        block.begin = begin;
        block.count = count;
        for (size_t s = 0; s < k.segments.size(); ++s) {
            const SegmentTrack& from = k.segments[s];
            KinematicsBlock::Segment& to = block.segments[s];
            to.X_GcsAcs.assign(from.X_GcsAcs.begin() + begin,
                               from.X_GcsAcs.begin() + begin + count);
            to.flags.assign(from.flags.begin() + begin, from.flags.begin() + begin + count);
            to.fitResidual_m.assign(from.fitResidual_m.begin() + begin,
                                    from.fitResidual_m.begin() + begin + count);
        }
        for (size_t l = 0; l < k.landmarks.size(); ++l) {
            const double* p = k.landmarks[l].p_GcsL.data() + 3 * begin;
            block.landmarks[l].assign(p, p + 3 * count);
        }
        for (size_t j = 0; j < k.joints.size(); ++j) {
            const JointAngles& from = k.joints[j];
            KinematicsBlock::Joint& to = block.joints[j];
            to.flags.assign(from.flags.begin() + begin, from.flags.begin() + begin + count);
            to.sets.resize(model.joints[j].angleSets.size());
            for (size_t s = 0; s < to.sets.size(); ++s) {
                const double* q = from.sets[s].data() + 3 * begin;
                to.sets[s].assign(q, q + 3 * count);
            }
        }
        stream.write(block);
    }
}

}  // namespace

ResultFile::ResultFile(const std::string& path, const Model& model, const InputFile& modelSource,
                       const ResultOptions& options)
    : impl_(std::make_unique<Impl>(path, options)) {
    const h5::Location root = impl_->file.getRoot();
    impl_->directFd = h5::findDirectDescriptor(root.id);
    writeRootAttributes(root, toString(options.angleUnit));

    h5::Handle keep;
    const h5::Location provenance = h5::makeChild(root, "provenance", keep);
    h5::writeStringDataset(provenance, "model_xml", model.sourceText);
    h5::writeStringDataset(provenance, "setup_xml", options.setupText);
    h5::writeAttribute(provenance.id, provenance, "model_file", modelSource.path);
    h5::writeAttribute(provenance.id, provenance, "model_sha256", modelSource.digest);
    h5::writeAttribute(provenance.id, provenance, "command_line", options.commandLine);
    impl_->models = h5::makeChild(provenance, "models", impl_->modelsGroup);
    impl_->addModel(model, modelSource);
    impl_->subjects = h5::makeChild(root, "subjects", impl_->subjectsGroup);
    impl_->firstModel = &model;
    impl_->firstModelSource = modelSource;
}

ResultFile::~ResultFile() = default;  // Impl's PartialFile removes an uncommitted file

void ResultFile::commit() {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    assert(impl_->open.empty() && "every subject begun must be finished or discarded");
    impl_->open.clear();
    impl_->modelsGroup.reset();
    impl_->subjectsGroup.reset();
    impl_->file.commit();
}

void ResultFile::markInterrupted(const std::string& signalName) {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    const h5::Location root = impl_->file.getRoot();
    h5::writeAttribute(root.id, root, "interrupted", signalName);
}

std::string makeTemporaryPath(const std::string& output) {
    return PartialFile::makeTemporaryPath(output);
}

void ResultFile::writeSubject(const SubjectResult& subject) {
    const Model& model = *impl_->firstModel;
    beginSubject(subject, model, impl_->firstModelSource);
    for (const TrialResult& trial : subject.trials) {
        const long n = trial.markers->frameCount();
        std::unique_ptr<TrialStream> stream = beginTrial(subject.id, trial, kDefaultBlockFrames);
        streamWholeTrial(model, trial.kinematics, n, kDefaultBlockFrames, *stream);
    }
    std::vector<std::string> digests;
    for (const TrialResult& trial : subject.trials) digests.push_back(trial.source.digest);
    finishSubject(subject.id, subject.staticSource.digest, digests);
}

void ResultFile::beginSubject(const SubjectResult& subject, const Model& model,
                              const InputFile& modelSource) {
    Impl& m = *impl_;
    std::lock_guard<std::mutex> lock(m.mutex);
    if (subject.id.empty() || h5::hasLink(m.subjects, subject.id))
        throw Error(ErrorContext{m.subjects.file, 0, "subject '" + subject.id + "'", -1},
                    "the subject is written twice");
    m.addModel(model, modelSource);
    auto open = std::make_unique<Impl::Open>();
    open->model = &model;
    open->calibration = subject.calibration;
    open->at = h5::makeChild(m.subjects, subject.id, open->group);
    const h5::Location& at = open->at;
    h5::writeAttribute(at.id, at, "status", std::string("incomplete"));
    h5::writeAttribute(at.id, at, "side", std::string(toString(subject.side)));
    h5::writeAttribute(at.id, at, "model_sha256", modelSource.digest);
    h5::writeAttribute(at.id, at, "model_file", modelSource.path);
    h5::writeAttribute(at.id, at, "static_file", subject.staticSource.path);
    h5::writeAttribute(at.id, at, "static_unit",
                       std::string(toString(subject.staticMarkers->fileUnit)));
    h5::writeAttribute(at.id, at, "static_frames",
                       static_cast<long>(subject.staticMarkers->frameCount()));
    if (!subject.resumeKey.empty()) h5::writeAttribute(at.id, at, "resume_key", subject.resumeKey);

    h5::Handle keepCalibration;
    const h5::Location calibration = h5::makeChild(at, "calibration", keepCalibration);
    for (size_t s = 0; s < model.segments.size(); ++s) {
        const SegmentCalibration& c = subject.calibration.segments[s];
        h5::Handle keepSegment;
        const h5::Location seg = h5::makeChild(calibration, model.segments[s].name, keepSegment);
        writePose(seg, "X_LcsAcs", c.X_LcsAcs, "anatomical frame in the technical frame (fixed)");
        writePose(seg, "X_GcsLcs", c.X_GcsLcs, "technical frame in the lab, static posture");
        writePose(seg, "X_GcsAcs", c.X_GcsAcs, "anatomical frame in the lab, static posture");
        if (std::isfinite(c.fitResidual_m))
            h5::writeAttribute(seg.id, seg, "fit_residual_m", c.fitResidual_m);
    }
    if (!model.landmarks.empty()) {
        std::vector<std::string> names;
        for (const LandmarkDef& l : model.landmarks) names.push_back(l.name);
        h5::Handle set;
        h5::writeDoubles(calibration, "landmarks", {names.size(), 3},
                         subject.calibration.landmarkValues_m.data(), &set);
        h5::writeAttribute(set.get(), calibration, "names", names);
        h5::writeAttribute(set.get(), calibration, "units", std::string("m"));
    }
    h5::Handle keepStatic;
    const h5::Location staticAt = h5::makeChild(at, "static", keepStatic);
    m.writeStaticJoints(staticAt, model, subject.calibration.staticAngles);
    open->trialsAt = h5::makeChild(at, "trials", open->trials);
    m.open[subject.id] = std::move(open);
}

std::unique_ptr<TrialStream> ResultFile::beginTrial(const std::string& subject,
                                                    const TrialResult& trial, long blockFrames) {
    Impl& m = *impl_;
    std::lock_guard<std::mutex> lock(m.mutex);
    Impl::Open& open = m.findOpen(subject);
    if (h5::hasLink(open.trialsAt, trial.name))
        throw Error(ErrorContext{trial.source.path, 0, "trial '" + trial.name + "'", -1},
                    "two trials of subject '" + subject + "' have this name");
    h5::Handle keep;
    const h5::Location at = h5::makeChild(open.trialsAt, trial.name, keep);
    const MarkerTrial& markers = *trial.markers;
    const size_t n = markers.time_s.size();
    h5::writeAttribute(at.id, at, "source_file", trial.source.path);
    open.trialNames.push_back(trial.name);
    h5::writeAttribute(at.id, at, "source_unit", std::string(toString(markers.fileUnit)));
    h5::writeAttribute(at.id, at, "frame_count", static_cast<long>(n));
    h5::writeAttribute(at.id, at, "rate_hz", markers.findSampleRate());
    h5::writeAttribute(at.id, at, "rate_source", markers.rateSource);
    for (const auto& [name, value] : trial.processing) h5::writeAttribute(at.id, at, name, value);
    return std::make_unique<TrialStreamImpl>(m, at, *open.model, open.calibration,
                                             markers.time_s.data(), static_cast<long>(n),
                                             blockFrames);
}

void ResultFile::finishSubject(const std::string& subject, const std::string& staticDigest,
                               const std::vector<std::string>& trialDigests) {
    Impl& m = *impl_;
    std::lock_guard<std::mutex> lock(m.mutex);
    Impl::Open& open = m.findOpen(subject);
    assert(trialDigests.size() == open.trialNames.size());
    const std::string kind = toString(m.options.checksum);
    h5::writeAttribute(open.at.id, open.at, "static_" + kind, staticDigest);
    for (size_t t = 0; t < open.trialNames.size(); ++t) {
        h5::Handle keep;
        const h5::Location trial = h5::openGroup(open.trialsAt, open.trialNames[t], keep);
        h5::writeAttribute(trial.id, trial, "source_" + kind, trialDigests[t]);
    }
    // The data reach the disk before the status can say "ok": the status is
    // set after this flush and reaches the disk with the next subject's flush
    // (or at commit). A run killed in between leaves it "incomplete", and a
    // resume computes that one subject again: never an "ok" without its data.
    h5::flushFile(open.at);
    h5::deleteAttribute(open.at.id, open.at, "status");
    h5::writeAttribute(open.at.id, open.at, "status", std::string("ok"));
    m.open.erase(subject);
}

void ResultFile::discardSubject(const std::string& subject) {
    Impl& m = *impl_;
    std::lock_guard<std::mutex> lock(m.mutex);
    m.open.erase(subject);
    h5::deleteLink(m.subjects, subject);
}

void ResultFile::writeFailedSubject(const std::string& id, const std::string& error) {
    Impl& m = *impl_;
    std::lock_guard<std::mutex> lock(m.mutex);
    if (h5::hasLink(m.subjects, id))
        throw Error(ErrorContext{m.subjects.file, 0, "subject '" + id + "'", -1},
                    "the subject is written twice");
    h5::Handle keep;
    const h5::Location at = h5::makeChild(m.subjects, id, keep);
    h5::writeAttribute(at.id, at, "status", std::string("failed"));
    h5::writeAttribute(at.id, at, "error", error);
}

void ResultFile::copySubject(const std::string& file, const std::string& id) {
    Impl& m = *impl_;
    std::lock_guard<std::mutex> lock(m.mutex);
    const h5::Handle source = h5::openFile(file);
    const h5::Location from{source.get(), file, "/"};
    h5::copyObject(from, "/subjects/" + id, m.subjects, id);
    h5::Handle keep;
    const h5::Location subject = h5::openGroup(from, "/subjects/" + id, keep);
    const std::string sha = h5::readTextAttribute(subject.id, subject, "model_sha256").value_or("");
    if (!sha.empty() && !h5::hasLink(m.models, sha) &&
        h5::hasLink(from, "/provenance/models/" + sha))
        h5::copyObject(from, "/provenance/models/" + sha, m.models, sha);
}

}  // namespace jointkin
