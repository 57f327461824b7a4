// Writing the HDF5 result file, layout docs/hdf5-layout.md. Reading its index
// is result_info.cpp, merging files result_merge.cpp.
#include "jointkin/result_file.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "jointkin/error.h"
#include "results/hdf5_util.h"
#include "results/partial_file.h"
#include "results/result_layout.h"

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
            std::fill(o, o + 16, std::numeric_limits<double>::quiet_NaN());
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

}  // namespace

struct ResultFile::Impl {
    PartialFile file;  // first, so it is closed after the groups below
    const Model& model;
    InputFile modelSource;
    ResultOptions options;
    h5::Handle subjectsGroup;
    h5::Location subjects;

    Impl(const std::string& path, const Model& m, const InputFile& source, const ResultOptions& o)
        : file(path), model(m), modelSource(source), options(o) {}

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

    void writeJoints(const h5::Location& parent, const std::vector<JointAngles>& joints) {
        h5::Handle keepJoints;
        const h5::Location jointsAt = h5::makeChild(parent, "joints", keepJoints);
        const double scale = 1 / radiansPer(options.angleUnit);
        for (size_t j = 0; j < model.joints.size(); ++j) {
            const JointDef& joint = model.joints[j];
            const JointAngles& angles = joints[j];
            h5::Handle keep;
            const h5::Location at = h5::makeChild(jointsAt, joint.name, keep);
            std::vector<std::string> setNames;
            for (const AngleSetDef& def : joint.angleSets) setNames.push_back(def.name);
            h5::writeAttribute(at.id, at, "proximal", model.segments[joint.proximal].name);
            h5::writeAttribute(at.id, at, "distal", model.segments[joint.distal].name);
            h5::writeAttribute(at.id, at, "side", std::string(toString(joint.side)));
            h5::writeAttribute(at.id, at, "angle_sets", setNames);
            const size_t n = angles.flags.size();
            for (size_t k = 0; k < joint.angleSets.size(); ++k) {
                const double* raw = angles.sets[k].data();
                h5::Handle set;
                h5::writeDoublesByRows(
                    at, joint.angleSets[k].name, {n, 3},
                    [&](hsize_t row, hsize_t rows, double* out) {
                        for (hsize_t i = 0; i < 3 * rows; ++i) out[i] = raw[3 * row + i] * scale;
                    },
                    &set);
                writeAngleAttributes(set.get(), at, joint, joint.angleSets[k]);
            }
            std::vector<unsigned char> valid(n);
            for (size_t f = 0; f < n; ++f) valid[f] = angles.isValid(static_cast<long>(f)) ? 1 : 0;
            h5::Handle validSet, flagSet;
            h5::writeBytes(at, "valid", n, valid.data(), &validSet);
            h5::writeAttribute(
                validSet.get(), at, "meaning",
                std::string("1 where both segments were built and angles are finite"));
            h5::writeBytes(at, "flags", n, angles.flags.data(), &flagSet);
            h5::writeAttribute(flagSet.get(), at, "flag_bits", std::string(kJointFlagBits));
        }
    }

    void writeTrial(const h5::Location& trials, const TrialResult& trial) {
        h5::Handle keep;
        const h5::Location at = h5::makeChild(trials, trial.name, keep);
        const MarkerTrial& markers = *trial.markers;
        const size_t n = markers.time_s.size();
        h5::writeAttribute(at.id, at, "source_file", trial.source.path);
        h5::writeAttribute(at.id, at, "source_sha256", trial.source.sha256);
        h5::writeAttribute(at.id, at, "source_unit", std::string(toString(markers.fileUnit)));
        h5::writeAttribute(at.id, at, "frame_count", static_cast<long>(n));
        for (const auto& [name, value] : trial.processing)
            h5::writeAttribute(at.id, at, name, value);
        h5::Handle timeSet;
        h5::writeDoubles(at, "time", {n}, markers.time_s.data(), &timeSet);
        h5::writeAttribute(timeSet.get(), at, "units", std::string("s"));

        h5::Handle keepSegments;
        const h5::Location segmentsAt = h5::makeChild(at, "segments", keepSegments);
        for (size_t s = 0; s < model.segments.size(); ++s) {
            const SegmentTrack& track = trial.kinematics.segments[s];
            h5::Handle keepSegment;
            const h5::Location seg = h5::makeChild(segmentsAt, model.segments[s].name, keepSegment);
            if (options.writePoses) {
                h5::Handle set;
                h5::writeDoublesByRows(
                    seg, "X_GcsAcs", {n, 4, 4},
                    [&](hsize_t row, hsize_t rows, double* out) {
                        packPoses(track.X_GcsAcs.data() + row, rows, out);
                    },
                    &set);
                h5::writeAttribute(set.get(), seg, "units", std::string("m"));
                h5::writeAttribute(set.get(), seg, "meaning",
                                   std::string("anatomical frame in the lab per frame; the "
                                               "technical frame is X_GcsAcs * inv(X_LcsAcs)"));
            }
            h5::Handle flagSet;
            h5::writeBytes(seg, "flags", n, track.flags.data(), &flagSet);
            h5::writeAttribute(flagSet.get(), seg, "flag_bits", std::string(kSegmentFlagBits));
            // Only rules that fit a cluster have residuals; the others are all NaN.
            const bool fitted = std::any_of(track.fitResidual_m.begin(), track.fitResidual_m.end(),
                                            [](double r) { return std::isfinite(r); });
            if (fitted && track.fitResidual_m.size() == n) {
                h5::Handle residual;
                h5::writeDoubles(seg, "fit_residual", {n}, track.fitResidual_m.data(), &residual);
                h5::writeAttribute(residual.get(), seg, "units", std::string("m"));
                h5::writeAttribute(
                    residual.get(), seg, "meaning",
                    std::string("RMS distance of the cluster markers from the fitted "
                                "cluster; NaN where the frame is flagged"));
            }
        }
        if (!trial.kinematics.landmarks.empty()) {
            h5::Handle keepLandmarks;
            const h5::Location landmarksAt = h5::makeChild(at, "landmarks", keepLandmarks);
            for (const LandmarkTrack& l : trial.kinematics.landmarks) {
                h5::Handle set;  // Matrix3Xd is column-major: its data are N x 3 row-major
                h5::writeDoubles(landmarksAt, model.landmarks[l.landmark].name, {n, 3},
                                 l.p_GcsL.data(), &set);
                h5::writeAttribute(set.get(), landmarksAt, "units", std::string("m"));
                h5::writeAttribute(set.get(), landmarksAt, "carried_by",
                                   model.segments[l.segment].name);
                h5::writeAttribute(
                    set.get(), landmarksAt, "meaning",
                    std::string("landmark in the lab per frame, carried by its segment's "
                                "cluster from the static trial; NaN where that segment "
                                "is flagged"));
            }
        }
        writeJoints(at, trial.kinematics.joints);
    }
};

ResultFile::ResultFile(const std::string& path, const Model& model, const InputFile& modelSource,
                       const ResultOptions& options)
    : impl_(std::make_unique<Impl>(path, model, modelSource, options)) {
    const h5::Location root = impl_->file.getRoot();
    writeRootAttributes(root, toString(options.angleUnit));

    h5::Handle keep;
    const h5::Location provenance = h5::makeChild(root, "provenance", keep);
    h5::writeStringDataset(provenance, "model_xml", model.sourceText);
    h5::writeStringDataset(provenance, "setup_xml", options.setupText);
    h5::writeAttribute(provenance.id, provenance, "model_file", modelSource.path);
    h5::writeAttribute(provenance.id, provenance, "model_sha256", modelSource.sha256);
    h5::writeAttribute(provenance.id, provenance, "command_line", options.commandLine);
    h5::Handle keepModels;
    const h5::Location models = h5::makeChild(provenance, "models", keepModels);
    h5::Handle modelSet;
    h5::writeStringDataset(models, modelSource.sha256, model.sourceText, &modelSet);
    h5::writeAttribute(modelSet.get(), models, "model_file", modelSource.path);
    impl_->subjects = h5::makeChild(root, "subjects", impl_->subjectsGroup);
}

ResultFile::~ResultFile() = default;  // Impl's PartialFile removes an uncommitted file

void ResultFile::commit() {
    impl_->subjectsGroup.reset();
    impl_->file.commit();
}

void ResultFile::writeSubject(const SubjectResult& subject) {
    Impl& m = *impl_;
    if (h5::hasLink(m.subjects, subject.id))
        throw Error(ErrorContext{m.subjects.file, 0, "subject '" + subject.id + "'", -1},
                    "the subject is written twice");
    h5::Handle keep;
    const h5::Location at = h5::makeChild(m.subjects, subject.id, keep);
    h5::writeAttribute(at.id, at, "status", std::string("ok"));
    h5::writeAttribute(at.id, at, "side", std::string(toString(subject.side)));
    h5::writeAttribute(at.id, at, "model_sha256", m.modelSource.sha256);
    h5::writeAttribute(at.id, at, "model_file", m.modelSource.path);
    h5::writeAttribute(at.id, at, "static_file", subject.staticSource.path);
    h5::writeAttribute(at.id, at, "static_sha256", subject.staticSource.sha256);
    h5::writeAttribute(at.id, at, "static_unit",
                       std::string(toString(subject.staticMarkers->fileUnit)));
    h5::writeAttribute(at.id, at, "static_frames",
                       static_cast<long>(subject.staticMarkers->frameCount()));

    h5::Handle keepCalibration;
    const h5::Location calibration = h5::makeChild(at, "calibration", keepCalibration);
    for (size_t s = 0; s < m.model.segments.size(); ++s) {
        const SegmentCalibration& c = subject.calibration.segments[s];
        h5::Handle keepSegment;
        const h5::Location seg = h5::makeChild(calibration, m.model.segments[s].name, keepSegment);
        writePose(seg, "X_LcsAcs", c.X_LcsAcs, "anatomical frame in the technical frame (fixed)");
        writePose(seg, "X_GcsLcs", c.X_GcsLcs, "technical frame in the lab, static posture");
        writePose(seg, "X_GcsAcs", c.X_GcsAcs, "anatomical frame in the lab, static posture");
        if (std::isfinite(c.fitResidual_m))
            h5::writeAttribute(seg.id, seg, "fit_residual_m", c.fitResidual_m);
    }
    if (!m.model.landmarks.empty()) {
        std::vector<std::string> names;
        for (const LandmarkDef& l : m.model.landmarks) names.push_back(l.name);
        h5::Handle set;
        h5::writeDoubles(calibration, "landmarks", {names.size(), 3},
                         subject.calibration.landmarkValues_m.data(), &set);
        h5::writeAttribute(set.get(), calibration, "names", names);
        h5::writeAttribute(set.get(), calibration, "units", std::string("m"));
    }
    h5::Handle keepStatic;
    const h5::Location staticAt = h5::makeChild(at, "static", keepStatic);
    m.writeJoints(staticAt, subject.calibration.staticAngles);

    h5::Handle keepTrials;
    const h5::Location trials = h5::makeChild(at, "trials", keepTrials);
    for (const TrialResult& trial : subject.trials) {
        if (h5::hasLink(trials, trial.name))
            throw Error(ErrorContext{trial.source.path, 0, "trial '" + trial.name + "'", -1},
                        "two trials of subject '" + subject.id + "' have this name");
        m.writeTrial(trials, trial);
    }
}

void ResultFile::writeFailedSubject(const std::string& id, const std::string& error) {
    Impl& m = *impl_;
    if (h5::hasLink(m.subjects, id))
        throw Error(ErrorContext{m.subjects.file, 0, "subject '" + id + "'", -1},
                    "the subject is written twice");
    h5::Handle keep;
    const h5::Location at = h5::makeChild(m.subjects, id, keep);
    h5::writeAttribute(at.id, at, "status", std::string("failed"));
    h5::writeAttribute(at.id, at, "error", error);
}

}  // namespace jointkin
