// The HDF5 result file, layout docs/hdf5-layout.md.
#include "jointkin/result_file.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>

#include "results/hdf5_util.h"
#include "jointkin/error.h"
#include "jointkin/version.h"

namespace jointkin {
namespace {

const char* const kSegmentFlagBits =
    "1: a cluster marker is missing (NaN); 2: cluster degenerate "
    "(coincident or collinear markers)";
const char* const kJointFlagBits =
    "1: proximal segment not built; 2: distal segment not built; "
    "4 << k: angle set k (attribute angle_sets) near gimbal lock";

std::string makeUtcTimestamp();

void writeRootAttributes(hid_t file, const h5::Location& root, const std::string& angleUnit) {
    h5::writeAttribute(file, root, "format", std::string("jointkin-results"));
    h5::writeAttribute(file, root, "format_version_major", static_cast<long>(kFormatVersionMajor));
    h5::writeAttribute(file, root, "format_version_minor", static_cast<long>(kFormatVersionMinor));
    h5::writeAttribute(file, root, "program", std::string("jointkin"));
    h5::writeAttribute(file, root, "program_version", std::string(kVersion));
    h5::writeAttribute(file, root, "created_utc", makeUtcTimestamp());
    h5::writeAttribute(file, root, "angle_unit", angleUnit);
    h5::writeAttribute(file, root, "length_unit", std::string("m"));
    h5::writeAttribute(file, root, "time_unit", std::string("s"));
}

std::string makeUtcTimestamp() {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
    return text;
}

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
    std::string finalPath, tempPath;
    const Model& model;
    InputFile modelSource;
    ResultOptions options;
    h5::Handle file;
    h5::Handle subjectsGroup;
    h5::Location subjects;
    bool committed = false;

    Impl(const std::string& path, const Model& m, const InputFile& source, const ResultOptions& o)
        : finalPath(path), model(m), modelSource(source), options(o) {}

    h5::Location root() const { return {file.get(), finalPath, "/"}; }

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
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported through Error
    const std::filesystem::path target(path);
    const std::filesystem::path folder =
        target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(folder))
        throw Error(ErrorContext{path, 0, "", -1},
                    "the output folder '" + folder.string() + "' does not exist");
    impl_->tempPath = path + ".partial-" + std::to_string(::getpid());
    const hid_t file = H5Fcreate(impl_->tempPath.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) h5::throwError(path, "/", "cannot create the output file " + impl_->tempPath);
    impl_->file = h5::Handle(file, H5Fclose);

    const h5::Location root = impl_->root();
    writeRootAttributes(file, root, toString(options.angleUnit));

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

ResultFile::~ResultFile() {
    if (impl_->committed) return;
    impl_->subjectsGroup.reset();
    impl_->file.reset();
    std::remove(impl_->tempPath.c_str());
}

void ResultFile::writeSubject(const SubjectResult& subject) {
    Impl& m = *impl_;
    if (H5Lexists(m.subjects.id, subject.id.c_str(), H5P_DEFAULT) > 0)
        throw Error(ErrorContext{m.finalPath, 0, "subject '" + subject.id + "'", -1},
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
        if (H5Lexists(trials.id, trial.name.c_str(), H5P_DEFAULT) > 0)
            throw Error(ErrorContext{trial.source.path, 0, "trial '" + trial.name + "'", -1},
                        "two trials of subject '" + subject.id + "' have this name");
        m.writeTrial(trials, trial);
    }
}

void ResultFile::writeFailedSubject(const std::string& id, const std::string& error) {
    Impl& m = *impl_;
    if (H5Lexists(m.subjects.id, id.c_str(), H5P_DEFAULT) > 0)
        throw Error(ErrorContext{m.finalPath, 0, "subject '" + id + "'", -1},
                    "the subject is written twice");
    h5::Handle keep;
    const h5::Location at = h5::makeChild(m.subjects, id, keep);
    h5::writeAttribute(at.id, at, "status", std::string("failed"));
    h5::writeAttribute(at.id, at, "error", error);
}

namespace {

std::string readStringAttribute(hid_t object, const char* name, const std::string& file,
                                const std::string& path) {
    if (H5Aexists(object, name) <= 0) return "";
    h5::Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
    h5::Handle type(H5Aget_type(attr.get()), H5Tclose);
    if (attr.get() < 0 || H5Tget_class(type.get()) != H5T_STRING)
        throw Error(ErrorContext{file, 0, path, -1},
                    std::string("attribute '") + name + "' is not text");
    h5::Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5T_CSET_UTF8);
    char* value = nullptr;
    if (H5Aread(attr.get(), memory.get(), &value) < 0)
        h5::throwError(file, path, std::string("cannot read ") + name);
    std::string text = value ? value : "";
    h5::Handle space(H5Aget_space(attr.get()), H5Sclose);
    H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, &value);
    return text;
}

long readIntAttribute(hid_t object, const char* name) {
    if (H5Aexists(object, name) <= 0) return -1;
    h5::Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
    int value = -1;
    H5Aread(attr.get(), H5T_NATIVE_INT, &value);
    return value;
}

h5::Handle openResultFile(const std::string& path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) h5::throwError(path, "/", "cannot open as an HDF5 file");
    h5::Handle handle(file, H5Fclose);
    if (readStringAttribute(file, "format", path, "/") != "jointkin-results")
        throw Error(ErrorContext{path, 0, "/", -1},
                    "not a jointkin result file (no format attribute)");
    if (readIntAttribute(file, "format_version_major") != kFormatVersionMajor)
        throw Error(ErrorContext{path, 0, "/", -1},
                    "result format major version " +
                        std::to_string(readIntAttribute(file, "format_version_major")) +
                        ", this jointkin reads " + std::to_string(kFormatVersionMajor));
    return handle;
}

herr_t collectName(hid_t, const char* name, const H5L_info_t*, void* data) {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
}

}  // namespace

ResultFileInfo readResultFileInfo(const std::string& path) {
    const h5::Handle file = openResultFile(path);
    ResultFileInfo info;
    info.angleUnit = readStringAttribute(file.get(), "angle_unit", path, "/");
    h5::Handle provenance(H5Gopen2(file.get(), "/provenance", H5P_DEFAULT), H5Gclose);
    if (provenance.get() < 0) h5::throwError(path, "/provenance", "missing");
    info.modelSha256 = readStringAttribute(provenance.get(), "model_sha256", path, "/provenance");
    h5::Handle subjects(H5Gopen2(file.get(), "/subjects", H5P_DEFAULT), H5Gclose);
    if (subjects.get() < 0) h5::throwError(path, "/subjects", "missing");
    std::vector<std::string> names;
    H5Literate(subjects.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collectName, &names);
    for (const std::string& id : names) {
        const std::string at = "/subjects/" + id;
        h5::Handle group(H5Gopen2(subjects.get(), id.c_str(), H5P_DEFAULT), H5Gclose);
        ResultFileInfo::Subject s;
        s.id = id;
        s.status = readStringAttribute(group.get(), "status", path, at);
        s.staticSha256 = readStringAttribute(group.get(), "static_sha256", path, at);
        s.modelSha256 = readStringAttribute(group.get(), "model_sha256", path, at);
        if (s.modelSha256.empty()) s.modelSha256 = info.modelSha256;  // layout 1.0
        if (H5Lexists(group.get(), "trials", H5P_DEFAULT) > 0) {
            h5::Handle trials(H5Gopen2(group.get(), "trials", H5P_DEFAULT), H5Gclose);
            std::vector<std::string> trialNames;
            H5Literate(trials.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collectName, &trialNames);
            for (const std::string& t : trialNames) {
                h5::Handle trial(H5Gopen2(trials.get(), t.c_str(), H5P_DEFAULT), H5Gclose);
                s.trialSha256.emplace_back(t, readStringAttribute(trial.get(), "source_sha256",
                                                                  path, at + "/trials/" + t));
            }
        }
        info.subjects.push_back(std::move(s));
    }
    return info;
}

namespace {

// Copies the model of a subject (SHA-256 `sha`) from `src` into the merged
// file `out`, unless it is there already. A layout 1.0 source has only
// /provenance/model_xml, its one model.
void copyModel(hid_t src, const std::string& file, const std::string& sha, hid_t out,
               const std::string& output, hid_t lcpl) {
    const std::string at = "/provenance/models/" + sha;
    const bool present = H5Lexists(out, "/provenance/models", H5P_DEFAULT) > 0 &&
                         H5Lexists(out, at.c_str(), H5P_DEFAULT) > 0;
    if (sha.empty() || present) return;
    const bool layout10 = H5Lexists(src, "/provenance/models", H5P_DEFAULT) <= 0;
    if (H5Ocopy(src, layout10 ? "/provenance/model_xml" : at.c_str(), out, at.c_str(), H5P_DEFAULT,
                lcpl) < 0)
        h5::throwError(output, at, "cannot copy from " + file);
}

}  // namespace

void mergeResultFiles(const std::vector<SubjectSource>& subjects, const std::string& output,
                      const std::string& commandLine) {
    if (subjects.empty()) throw Error(ErrorContext{output, 0, "", -1}, "nothing to merge");
    std::map<std::string, ResultFileInfo> infos;
    for (const SubjectSource& s : subjects)
        if (!infos.count(s.file)) infos[s.file] = readResultFileInfo(s.file);
    const ResultFileInfo& first = infos[subjects.front().file];
    std::map<std::string, std::string> seen;
    for (const SubjectSource& s : subjects) {
        const ResultFileInfo& info = infos[s.file];
        if (info.angleUnit != first.angleUnit)
            throw Error(ErrorContext{s.file, 0, "/", -1}, "angles in " + info.angleUnit + ", but " +
                                                              subjects.front().file + " has " +
                                                              first.angleUnit);
        if (const auto it = seen.find(s.id); it != seen.end())
            throw Error(ErrorContext{s.file, 0, "subject '" + s.id + "'", -1},
                        "also in " + it->second);
        seen[s.id] = s.file;
    }
    const std::string temp = output + ".partial-" + std::to_string(::getpid());
    struct Cleanup {
        std::string path;
        bool keep = false;
        ~Cleanup() {
            if (!keep) std::remove(path.c_str());
        }
    } cleanup{temp};
    {
        const hid_t id = H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        if (id < 0) h5::throwError(output, "/", "cannot create the merged file " + temp);
        h5::Handle out(id, H5Fclose);
        const h5::Location root{id, output, "/"};
        writeRootAttributes(id, root, first.angleUnit);
        std::vector<std::string> sources;
        for (const auto& [file, info] : infos) sources.push_back(file);
        h5::writeAttribute(id, root, "merged_from", sources);
        h5::writeAttribute(id, root, "merge_command_line", commandLine);
        h5::Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
        H5Pset_create_intermediate_group(lcpl.get(), 1);
        {
            h5::Handle src = openResultFile(subjects.front().file);
            if (H5Ocopy(src.get(), "/provenance", id, "/provenance", H5P_DEFAULT, lcpl.get()) < 0)
                h5::throwError(output, "/provenance", "cannot copy from " + subjects.front().file);
        }
        h5::Handle keep;
        const h5::Location subjectsAt = h5::makeChild(root, "subjects", keep);
        for (const SubjectSource& s : subjects) {
            h5::Handle src = openResultFile(s.file);
            const std::string path = "/subjects/" + s.id;
            if (H5Ocopy(src.get(), path.c_str(), subjectsAt.id, s.id.c_str(), H5P_DEFAULT,
                        lcpl.get()) < 0)
                h5::throwError(output, path, "cannot copy from " + s.file);
            for (const ResultFileInfo::Subject& info : infos[s.file].subjects) {
                if (info.id != s.id || info.status != "ok") continue;
                copyModel(src.get(), s.file, info.modelSha256, id, output, lcpl.get());
                // A layout 1.0 subject names no model; in the merged file the
                // first source's /provenance would then speak for it.
                h5::Handle group(H5Gopen2(subjectsAt.id, s.id.c_str(), H5P_DEFAULT), H5Gclose);
                if (H5Aexists(group.get(), "model_sha256") <= 0) {
                    const h5::Location at{group.get(), output, path};
                    h5::writeAttribute(group.get(), at, "model_sha256", info.modelSha256);
                    h5::Handle provenance(H5Gopen2(src.get(), "/provenance", H5P_DEFAULT),
                                          H5Gclose);
                    h5::writeAttribute(
                        group.get(), at, "model_file",
                        readStringAttribute(provenance.get(), "model_file", s.file, "/provenance"));
                }
            }
        }
        keep.reset();
        if (H5Fflush(id, H5F_SCOPE_GLOBAL) < 0) h5::throwError(output, "/", "cannot flush");
    }
    std::error_code error;
    std::filesystem::rename(temp, output, error);
    if (error)
        throw Error(ErrorContext{output, 0, "", -1},
                    "cannot move the merged file into place: " + error.message());
    cleanup.keep = true;
}

void ResultFile::commit() {
    Impl& m = *impl_;
    m.subjectsGroup.reset();
    if (H5Fflush(m.file.get(), H5F_SCOPE_GLOBAL) < 0)
        h5::throwError(m.finalPath, "/", "cannot flush the output file");
    m.file.reset();
    std::error_code error;
    std::filesystem::rename(m.tempPath, m.finalPath, error);
    if (error)
        throw Error(ErrorContext{m.finalPath, 0, "", -1},
                    "cannot move the finished file into place: " + error.message());
    m.committed = true;
}

}  // namespace jointkin
