// Calibration and joint angles, after the source document:
//   X_LcsAcs   = ~X_GcsLcs * X_GcsAcs          (static trial, per segment)
//   X_GcsAcs   = X_GcsLcs * X_LcsAcs           (every dynamic frame)
//   X_ProxDist = ~X_GcsProxAcs * X_GcsDistAcs  (every joint, every frame)
// Notation: docs/notation.md.
#include "jointkin/kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "bulk_math.h"
#include "jointkin/error.h"

namespace jointkin {
namespace {

constexpr long kBlockFrames = 1 << 12;  // frames per pass: a block's working memory stays in L2
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Where the model uses `marker`, for error messages: "segment 'thigh' (file:line)".
std::string describeMarkerUse(const Model& model, const std::string& marker) {
    for (const SegmentDef& s : model.segments) {
        const std::vector<std::string>& names = s.technical->markerNames();
        if (std::find(names.begin(), names.end(), marker) != names.end())
            return "technical frame of segment '" + s.name + "' (" + s.where.file + ":" +
                   std::to_string(s.where.line) + ")";
    }
    for (const LandmarkDef& l : model.landmarks)
        if (std::find(l.points.begin(), l.points.end(), marker) != l.points.end())
            return "landmark '" + l.name + "' (" + l.where.file + ":" +
                   std::to_string(l.where.line) + ")";
    for (const SegmentDef& s : model.segments) {
        const AnatomicalFrameDef& a = s.anatomical;
        for (const std::string* p :
             {&a.origin, &a.primary.from, &a.primary.to, &a.secondary.from, &a.secondary.to})
            if (*p == marker)
                return "anatomical frame of segment '" + s.name + "' (" + a.where.file + ":" +
                       std::to_string(a.where.line) + ")";
    }
    return "the model";
}

void checkModelMarkers(const Model& model, const MarkerTrial& trial,
                       const std::vector<std::string>& names, const char* role) {
    std::ostringstream missing;
    int count = 0;
    for (const std::string& name : names) {
        if (trial.findMarker(name) >= 0) continue;
        missing << "\n  marker '" << name << "' used by " << describeMarkerUse(model, name);
        ++count;
    }
    if (count == 0) return;
    std::string available;
    for (const std::string& l : trial.labels) available += (available.empty() ? "" : " ") + l;
    throw Error(ErrorContext{trial.sourceFile, 0, "", -1},
                std::string(role) + " trial lacks " + std::to_string(count) +
                    " marker(s) that the model needs:" + missing.str() +
                    "\n  the trial has: " + (available.empty() ? "(no markers)" : available));
}

SimTK::Vec3 getMarker(const MarkerTrial& trial, int marker, long frame) {
    const double* p = trial.positions[marker].data() + 3 * frame;
    return {p[0], p[1], p[2]};
}

bool isFinite(const SimTK::Vec3& v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Points of the static posture: markers and the landmarks derived from them.
class StaticPoints {
  public:
    StaticPoints(const Model& model, const MarkerTrial& trial) : model_(model), trial_(trial) {
        for (const LandmarkDef& l : model.landmarks) {
            SimTK::Vec3 sum(0);
            for (const std::string& p : l.points) sum += find(p, "landmark '" + l.name + "'");
            landmarks_.push_back(sum / static_cast<double>(l.points.size()));
        }
    }

    /// Position (m, Gcs) of a landmark or marker; throws naming `user` if NaN.
    SimTK::Vec3 find(const std::string& name, const std::string& user) const {
        const int l = model_.findLandmark(name);
        if (l >= 0 && l < static_cast<int>(landmarks_.size())) return landmarks_[l];
        const int m = trial_.findMarker(name);
        if (m < 0)
            throw Error(ErrorContext{trial_.sourceFile, 0, name, -1},
                        "static trial lacks this marker, needed by " + user);
        const SimTK::Vec3 p = getMarker(trial_, m, 0);
        if (!isFinite(p))
            throw Error(ErrorContext{trial_.sourceFile, 0, name, 0},
                        "marker is missing (NaN) in the static trial, needed by " + user);
        return p;
    }

    const std::vector<SimTK::Vec3>& landmarks() const { return landmarks_; }

  private:
    const Model& model_;
    const MarkerTrial& trial_;
    std::vector<SimTK::Vec3> landmarks_;
};

const char* describeFrameFlag(unsigned char flag) {
    if (flag & FrameMissingMarker) return "a cluster marker is missing (NaN)";
    if (flag & FrameDegenerate) return "the cluster markers coincide or are collinear";
    return "unknown";
}

// X_GcsLcs of `segment` for frames [begin, begin + n) of `trial`.
void calcTechnicalPoses(const SegmentDef& segment, const MarkerTrial& trial, long begin, long n,
                        SimTK::Transform* X_GcsLcs, unsigned char* flags) {
    const std::vector<std::string>& names = segment.technical->markerNames();
    std::vector<const double*> markers(names.size());
    for (size_t k = 0; k < names.size(); ++k)
        markers[k] = trial.positions[trial.findMarker(names[k])].data() + 3 * begin;
    segment.technical->calcPoses(markers.data(), n, X_GcsLcs, flags);
}

SimTK::Transform calcAnatomicalPose(const SegmentDef& segment, const StaticPoints& points) {
    const AnatomicalFrameDef& a = segment.anatomical;
    const std::string user = "the anatomical frame of segment '" + segment.name + "'";
    const SimTK::Vec3 origin = points.find(a.origin, user);
    const SimTK::Vec3 d_primary =
        points.find(a.primary.to, user) - points.find(a.primary.from, user);
    const SimTK::Vec3 d_secondary =
        points.find(a.secondary.to, user) - points.find(a.secondary.from, user);
    SimTK::Rotation R_GcsAcs;
    if (!calcRotationFromTwoAxes(a.primary.label, d_primary, a.secondary.label, d_secondary,
                                 SimTK::Pi / 180, R_GcsAcs))
        throw Error(ErrorContext{a.where.file, a.where.line, "segment '" + segment.name + "'", -1},
                    "in the static trial the primary axis (" + a.primary.from + " -> " +
                        a.primary.to + ") and secondary axis (" + a.secondary.from + " -> " +
                        a.secondary.to + ") are zero or within 1 degree of parallel");
    return SimTK::Transform(R_GcsAcs, origin);
}

// Clinical angles of one angle set for frames [begin, begin + count) into
// `angles`, from the joint rotations R_ProxDist[0, count). Frames already
// flagged invalid get NaN; valid ones near gimbal lock get the set's flag bit.
void storeAngleSetBlock(const AngleSetDef& set, size_t setIndex, const SimTK::Mat33* R_ProxDist,
                        long begin, long count, std::vector<double>& q,
                        std::vector<double>& scratch, JointAngles& angles) {
    q.resize(3 * count);
    set.convention->calcAngles(R_ProxDist, count, q.data(), scratch);
    auto& out = angles.sets[setIndex];
    const auto gimbalBit = static_cast<unsigned char>(1u << (kJointGimbalBit0 + setIndex));
    for (long f = 0; f < count; ++f) {
        const long g = begin + f;
        if (!angles.isValid(g)) {
            out.row(g).setConstant(kNaN);
            continue;
        }
        const double* qf = &q[3 * f];
        for (int c = 0; c < 3; ++c) {
            const AngleDef& a = set.angles[c];
            out(g, c) = a.sign * qf[a.rotation] + a.offset_rad;
        }
        if (set.convention->isNearSingularity(qf, set.gimbalMargin_rad))
            angles.flags[g] |= gimbalBit;
    }
}

JointAngles makeJointAngles(const JointDef& joint, long n) {
    JointAngles angles;
    for (size_t k = 0; k < joint.angleSets.size(); ++k)
        angles.sets.emplace_back(Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>(n, 3));
    angles.flags.assign(n, JointOk);
    return angles;
}

}  // namespace

void checkMarkersPresent(const MarkerTrial& trial, const std::vector<std::string>& names,
                         const std::string& what) {
    std::string missing;
    for (const std::string& name : names)
        if (trial.findMarker(name) < 0) missing += (missing.empty() ? "'" : ", '") + name + "'";
    if (!missing.empty())
        throw Error(ErrorContext{trial.sourceFile, 0, "", -1},
                    "trial lacks marker(s) " + missing + " needed by " + what);
}

SimTK::Vec3 calcClinicalAngles(const SimTK::Rotation& R_ProxDist, const AngleSetDef& set) {
    double q[3];
    std::vector<double> scratch;
    set.convention->calcAngles(&R_ProxDist.asMat33(), 1, q, scratch);
    SimTK::Vec3 clinical;
    for (int c = 0; c < 3; ++c)
        clinical[c] = set.angles[c].sign * q[set.angles[c].rotation] + set.angles[c].offset_rad;
    return clinical;
}

Calibration calcCalibration(const Model& model, const MarkerTrial& staticInput) {
    if (staticInput.frameCount() < 1)
        throw Error(ErrorContext{staticInput.sourceFile, 0, "", -1},
                    "the static trial has no frames");
    const MarkerTrial staticTrial =
        staticInput.frameCount() == 1 ? staticInput : calcStaticMean(staticInput);
    checkModelMarkers(model, staticTrial, model.calcStaticMarkers(), "static");
    const StaticPoints points(model, staticTrial);

    Calibration calibration;
    for (const SimTK::Vec3& p : points.landmarks())
        calibration.landmarkValues_m.insert(calibration.landmarkValues_m.end(), {p[0], p[1], p[2]});
    for (const SegmentDef& segment : model.segments) {
        SegmentCalibration c;
        unsigned char flag = FrameOk;
        calcTechnicalPoses(segment, staticTrial, 0, 1, &c.X_GcsLcs, &flag);
        if (flag != FrameOk) {
            std::string markers;
            for (const std::string& m : segment.technical->markerNames()) markers += " " + m;
            throw Error(
                ErrorContext{staticTrial.sourceFile, 0, "segment '" + segment.name + "'", 0},
                std::string("cannot build the technical frame in the static trial: ") +
                    describeFrameFlag(flag) + " (markers" + markers + ")");
        }
        c.X_GcsAcs = calcAnatomicalPose(segment, points);
        c.X_LcsAcs = ~c.X_GcsLcs * c.X_GcsAcs;
        calibration.segments.push_back(c);
    }
    for (const JointDef& joint : model.joints) {
        JointAngles angles = makeJointAngles(joint, 1);
        const SimTK::Mat33 R_ProxDist = (~calibration.segments[joint.proximal].X_GcsAcs.R() *
                                         calibration.segments[joint.distal].X_GcsAcs.R())
                                            .asMat33();
        std::vector<double> q, scratch;
        for (size_t k = 0; k < joint.angleSets.size(); ++k)
            storeAngleSetBlock(joint.angleSets[k], k, &R_ProxDist, 0, 1, q, scratch, angles);
        calibration.staticAngles.push_back(std::move(angles));
    }
    return calibration;
}

TrialKinematics calcTrialKinematics(const Model& model, const Calibration& calibration,
                                    const MarkerTrial& trial, const ProgressFn& progress) {
    TrialKinematics result;
    calcTrialKinematics(model, calibration, trial, result, progress);
    return result;
}

void calcTrialKinematics(const Model& model, const Calibration& calibration,
                         const MarkerTrial& trial, TrialKinematics& result,
                         const ProgressFn& progress) {
    checkModelMarkers(model, trial, model.calcDynamicMarkers(), "dynamic");
    const long n = trial.frameCount();
    result.segments.resize(model.segments.size());
    for (SegmentTrack& track : result.segments) {
        track.X_GcsAcs.clear();
        if (track.X_GcsAcs.capacity() < static_cast<size_t>(n)) {
            track.X_GcsAcs = std::vector<SimTK::Transform>();
            track.X_GcsAcs.reserve(n);
            adviseHugePages(track.X_GcsAcs.data(), n * sizeof(SimTK::Transform));
        }
        track.flags.resize(n);
    }
    result.joints.resize(model.joints.size());
    for (size_t j = 0; j < model.joints.size(); ++j) {
        JointAngles& angles = result.joints[j];
        angles.sets.resize(model.joints[j].angleSets.size());
        for (auto& set : angles.sets) set.resize(n, 3);  // keeps the memory when n is unchanged
        angles.flags.assign(n, JointOk);
    }

    // Working memory for one block, reused: technical poses, joint rotations,
    // raw angles and the batch atan2's scratch.
    std::vector<SimTK::Transform> X_GcsLcs(std::min(kBlockFrames, n));
    std::vector<SimTK::Mat33> R_ProxDist(X_GcsLcs.size());
    std::vector<double> q(3 * X_GcsLcs.size()), scratch;
    for (long begin = 0; begin < n; begin += kBlockFrames) {
        const long count = std::min(kBlockFrames, n - begin);
        for (size_t s = 0; s < model.segments.size(); ++s) {
            SegmentTrack& track = result.segments[s];
            calcTechnicalPoses(model.segments[s], trial, begin, count, X_GcsLcs.data(),
                               &track.flags[begin]);
            const SimTK::Transform& X_LcsAcs = calibration.segments[s].X_LcsAcs;
            for (long f = 0; f < count; ++f) track.X_GcsAcs.push_back(X_GcsLcs[f] * X_LcsAcs);
        }
        for (size_t j = 0; j < model.joints.size(); ++j) {
            const JointDef& joint = model.joints[j];
            const SegmentTrack& prox = result.segments[joint.proximal];
            const SegmentTrack& dist = result.segments[joint.distal];
            JointAngles& angles = result.joints[j];
            for (long f = 0; f < count; ++f) {
                const long g = begin + f;
                unsigned char flag = JointOk;
                if (prox.flags[g] != FrameOk) flag |= JointProximalInvalid;
                if (dist.flags[g] != FrameOk) flag |= JointDistalInvalid;
                angles.flags[g] = flag;
                R_ProxDist[f] = (~prox.X_GcsAcs[g].R() * dist.X_GcsAcs[g].R()).asMat33();
            }
            for (size_t k = 0; k < joint.angleSets.size(); ++k)
                storeAngleSetBlock(joint.angleSets[k], k, R_ProxDist.data(), begin, count, q,
                                   scratch, angles);
        }
        if (progress) progress(begin + count, n);
    }
}

}  // namespace jointkin
