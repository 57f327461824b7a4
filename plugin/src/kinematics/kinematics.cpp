// Calibration and joint angles, after the source document:
//   X_LcsAcs   = ~X_GcsLcs * X_GcsAcs          (static trial, per segment)
//   X_GcsAcs   = X_GcsLcs * X_LcsAcs           (every dynamic frame)
//   X_ProxDist = ~X_GcsProxAcs * X_GcsDistAcs  (every joint, every frame)
//   p_LcsL     = ~X_GcsLcs * p_GcsL            (a carried landmark, static trial)
//   p_GcsL     = X_GcsLcs * p_LcsL             (the same, every dynamic frame)
// Notation: docs/notation.md.
#include "jointkin/kinematics.h"

#include "jointkin/kinematics_block.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "jointkin/error.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {
namespace {

/// Two pelvis points closer than this are one point.
constexpr double kSamePoint_m = 1e-9;

// Where the model uses `marker`, for error messages: "segment 'thigh' (file:line)".
std::string describeMarkerUse(const Model& model, const std::string& marker) {
    auto at = [](const SourceLocation& where) {
        return " (" + where.file + ":" + std::to_string(where.line) + ")";
    };
    for (const SegmentDef& s : model.segments) {
        const std::vector<std::string>& names = s.technical->markerNames();
        if (std::find(names.begin(), names.end(), marker) != names.end())
            return "technical frame of segment '" + s.name + "'" + at(s.where);
    }
    for (const LandmarkDef& l : model.landmarks)
        if (std::find(l.points.begin(), l.points.end(), marker) != l.points.end())
            return "landmark '" + l.name + "'" + at(l.where);
    for (const SegmentDef& s : model.segments) {
        const AnatomicalFrameDef& a = s.anatomical;
        for (const std::string* p :
             {&a.origin, &a.primary.from, &a.primary.to, &a.primary.from2, &a.primary.to2,
              &a.secondary.from, &a.secondary.to, &a.secondary.from2, &a.secondary.to2})
            if (*p == marker) return "anatomical frame of segment '" + s.name + "'" + at(a.where);
    }
    return "the model";
}

// What to tell a user whose trial lacks `name`: the labels it may have
// meant, or that the file holds it as something other than a marker.
std::string describeAbsentMarker(const MarkerTrial& trial, const std::string& name) {
    for (const NonMarkerPoint& p : trial.nonMarkerPoints)
        if (p.label == name)
            return "; the file holds it as a " + p.type + " point, not a marker position";
    const std::vector<std::string> near = text::findNearestNames(name, trial.labels);
    if (near.empty()) return "; no label of the trial is near it";
    std::string text = "; nearest labels in the trial:";
    for (const std::string& n : near) text += " " + n;
    return text;
}

void checkModelMarkers(const Model& model, const MarkerTrial& trial,
                       const std::vector<std::string>& names, const char* role) {
    std::ostringstream missing;
    int count = 0;
    for (const std::string& name : names) {
        if (trial.findMarker(name) >= 0) continue;
        missing << "\n  marker '" << name << "' used by " << describeMarkerUse(model, name)
                << describeAbsentMarker(trial, name);
        ++count;
    }
    if (count == 0) return;
    throw Error(ErrorContext{trial.sourceFile, 0, "", -1},
                std::string(role) + " trial lacks " + std::to_string(count) +
                    " marker(s) that the model needs:" + missing.str() + "\n  the trial has " +
                    std::to_string(trial.markerCount()) +
                    " marker labels (jointkin inspect lists them)");
}

SimTK::Vec3 getMarker(const MarkerTrial& trial, int marker, long frame) {
    const double* p = trial.positions[marker].data() + 3 * frame;
    return {p[0], p[1], p[2]};
}

const char* describeFrameFlag(unsigned char flag) {
    if (flag & FrameMissingMarker) return "a cluster marker is missing (NaN)";
    if (flag & FrameDegenerate) return "the cluster markers coincide or are collinear";
    return "unknown";
}

std::string describeLocation(const SourceLocation& where) {
    return where.file + ":" + std::to_string(where.line);
}

// Where in the static trial a value was looked for: its one frame, or the
// mean of all of them (calcStaticMean), which is missing only where every
// frame is.
struct StaticSource {
    long frames = 1;  ///< frames of the file; more than 1: they were averaged

    ErrorContext at(const std::string& file, const std::string& item) const {
        return ErrorContext{file, 0, item, frames > 1 ? -1 : 0};
    }
    std::string describe() const {
        if (frames <= 1) return "the static trial";
        return "the static trial (the mean of its " + std::to_string(frames) + " frames)";
    }
    std::string describeMissing() const {
        if (frames <= 1) return "is missing (NaN) in the static trial";
        return "is missing (NaN) in all " + std::to_string(frames) +
               " frames of the static trial, which are averaged into its one posture";
    }
};

// The static posture: markers, the landmarks derived from them (in model
// order) and the segments' frames. Anatomical frames are built on demand,
// once, because an OffsetPoint may need one before the later landmarks exist.
class StaticPosture {
  public:
    StaticPosture(const Model& model, const MarkerTrial& trial, StaticSource source,
                  const std::vector<SegmentCalibration>& segments)
        : model_(model),
          trial_(trial),
          source_(source),
          segments_(segments),
          anatomical_(segments.size()) {}

    void evaluateLandmarks() {
        for (const LandmarkDef& l : model_.landmarks) landmarks_.push_back(calcLandmark(l));
    }

    /// Position (m, Gcs) of a landmark or marker; throws naming `user` if NaN.
    SimTK::Vec3 findPoint(const std::string& name, const std::string& user) const {
        const int l = model_.findLandmark(name);
        if (l >= 0) {
            if (l < static_cast<int>(landmarks_.size())) return landmarks_[l];
            const LandmarkDef& d = model_.landmarks[l];
            throw Error(ErrorContext{d.where.file, d.where.line, "landmark '" + name + "'", -1},
                        "is used by " + user + " before it is evaluated (declare it above)");
        }
        const int m = trial_.findMarker(name);
        if (m < 0)
            throw Error(ErrorContext{trial_.sourceFile, 0, name, -1},
                        "static trial lacks this marker, needed by " + user);
        const SimTK::Vec3 p = getMarker(trial_, m, 0);
        if (!p.isFinite())
            throw Error(source_.at(trial_.sourceFile, name),
                        "marker " + source_.describeMissing() + ", needed by " + user);
        return p;
    }

    /// X_GcsAcs of segment `s` in the static posture.
    const SimTK::Transform& findAnatomicalPose(int s) {
        if (!anatomical_[s]) anatomical_[s] = calcAnatomicalPose(s);
        return *anatomical_[s];
    }

    const std::vector<SimTK::Vec3>& getLandmarks() const { return landmarks_; }

  private:
    SimTK::Vec3 calcLandmark(const LandmarkDef& l) {
        const std::string user = "landmark '" + l.name + "'";
        switch (l.kind) {
            case LandmarkDef::Kind::Midpoint: {
                SimTK::Vec3 sum(0);
                for (const std::string& p : l.points) sum += findPoint(p, user);
                return sum / static_cast<double>(l.points.size());
            }
            case LandmarkDef::Kind::WeightedPoint: {
                SimTK::Vec3 sum(0);
                for (size_t k = 0; k < l.points.size(); ++k)
                    sum += l.weights[k] * findPoint(l.points[k], user);
                return sum;
            }
            case LandmarkDef::Kind::OffsetPoint: {
                const SimTK::Transform& X_GcsFrame = l.frame == LandmarkDef::Frame::Technical
                                                         ? segments_[l.segment].X_GcsLcs
                                                         : findAnatomicalPose(l.segment);
                const SimTK::Vec3 p_GcsFrom =
                    l.points.empty() ? X_GcsFrame.p() : findPoint(l.points[0], user);
                return p_GcsFrom + X_GcsFrame.R() * l.offset_m;
            }
            case LandmarkDef::Kind::HipJointCentre: {
                // points: both ASIS, then both PSIS or the sacrum (the PSIS midpoint).
                SimTK::Vec3 p[4], p_GcsHjc;
                for (size_t k = 0; k < 4; ++k)
                    p[k] = findPoint(l.points[std::min(k, l.points.size() - 1)], user);
                if (l.points.size() == 4 && (p[2] - p[3]).norm() < kSamePoint_m)
                    throw Error(ErrorContext{l.where.file, l.where.line, user, -1},
                                "in the static trial " + trial_.sourceFile + " psis_right '" +
                                    l.points[2] + "' and psis_left '" + l.points[3] +
                                    "' are one point: for one sacral marker write sacrum= in "
                                    "place of the two PSIS");
                if (!calcHipJointCentre(l.method, l.side != Side::Left, p[0], p[1], p[2], p[3],
                                        p_GcsHjc))
                    throw Error(ErrorContext{l.where.file, l.where.line, user, -1},
                                "in the static trial " + trial_.sourceFile +
                                    " the pelvis frame cannot be built: the ASIS coincide or the "
                                    "PSIS midpoint lies on the line through the ASIS");
                return p_GcsHjc;
            }
        }
        return SimTK::Vec3(kNaN);
    }

    SimTK::Vec3 calcDirection(const AxisDef& axis, const std::string& user) const {
        const SimTK::Vec3 d = findPoint(axis.to, user) - findPoint(axis.from, user);
        if (!axis.isCross()) return d;
        return SimTK::cross(d, findPoint(axis.to2, user) - findPoint(axis.from2, user));
    }

    static std::string describeAxis(const AxisDef& axis) {
        std::string text = "(" + axis.from + " -> " + axis.to + ")";
        if (axis.isCross()) text += " x (" + axis.from2 + " -> " + axis.to2 + ")";
        return text;
    }

    SimTK::Transform calcAnatomicalPose(int s) const {
        const SegmentDef& segment = model_.segments[s];
        if (segment.tracked) return segments_[s].X_GcsLcs;  // the rule builds the Acs itself
        const AnatomicalFrameDef& a = segment.anatomical;
        const std::string user = "the anatomical frame of segment '" + segment.name + "'";
        const SimTK::Vec3 origin = findPoint(a.origin, user);
        SimTK::Rotation R_GcsAcs;
        if (!calcRotationFromTwoAxes(a.primary.label, calcDirection(a.primary, user),
                                     a.secondary.label, calcDirection(a.secondary, user), kPi / 180,
                                     R_GcsAcs))
            throw Error(
                ErrorContext{a.where.file, a.where.line, "segment '" + segment.name + "'", -1},
                "in the static trial the primary axis " + describeAxis(a.primary) +
                    " and secondary axis " + describeAxis(a.secondary) +
                    " are zero or within 1 degree of parallel");
        return SimTK::Transform(R_GcsAcs, origin);
    }

    const Model& model_;
    const MarkerTrial& trial_;
    StaticSource source_;
    const std::vector<SegmentCalibration>& segments_;
    std::vector<SimTK::Vec3> landmarks_;
    std::vector<std::optional<SimTK::Transform>> anatomical_;
};

JointAngles makeJointAngles(const JointDef& joint, long n) {
    JointAngles angles;
    for (size_t k = 0; k < joint.angleSets.size(); ++k)
        angles.sets.emplace_back(Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>(n, 3));
    angles.flags.assign(n, JointOk);
    return angles;
}

// The static posture's joint angles from the segments' static X_GcsAcs; NaN
// poses give NaN angles flagged as not built.
void calcStaticAngles(const Model& model, Calibration& calibration) {
    for (const JointDef& joint : model.joints) {
        JointAngles angles = makeJointAngles(joint, 1);
        const auto isBuilt = [&](int s) { return calibration.segments[s].X_GcsAcs.p().isFinite(); };
        if (!isBuilt(joint.proximal)) angles.flags[0] |= JointProximalInvalid;
        if (!isBuilt(joint.distal)) angles.flags[0] |= JointDistalInvalid;
        const SimTK::Mat33 R_ProxDist = (~calibration.segments[joint.proximal].X_GcsAcs.R() *
                                         calibration.segments[joint.distal].X_GcsAcs.R())
                                            .asMat33();
        std::vector<double> scratch;
        for (size_t k = 0; k < joint.angleSets.size(); ++k) {
            const AngleSetDef& set = joint.angleSets[k];
            double q[3];
            set.convention->calcAngles(&R_ProxDist, 1, q, scratch);
            if (isJointValid(angles.flags[0]) &&
                set.convention->isNearSingularity(q, set.gimbalMargin_rad))
                angles.flags[0] |= static_cast<unsigned char>(1u << (kJointGimbalBit0 + k));
            for (int c = 0; c < 3; ++c)
                angles.sets[k](0, c) =
                    set.angles[c].sign * q[set.angles[c].rotation] + set.angles[c].offset_rad;
        }
        calibration.staticAngles.push_back(std::move(angles));
    }
}
}  // namespace

void checkTrialMarkers(const Model& model, const MarkerTrial& trial) {
    checkModelMarkers(model, trial, model.listDynamicMarkers(), "dynamic");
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
    const StaticSource source{staticInput.frameCount()};
    checkModelMarkers(model, staticTrial, model.listStaticMarkers(), "static");

    Calibration calibration;
    calibration.segments.resize(model.segments.size());
    for (size_t s = 0; s < model.segments.size(); ++s) {
        const SegmentDef& segment = model.segments[s];
        SegmentCalibration& c = calibration.segments[s];
        const std::string item = "segment '" + segment.name + "'";
        try {
            c.technical = segment.technical->calibrate(staticTrial);
        } catch (const Error& e) {
            throw Error(ErrorContext{e.where().file, e.where().line, item, e.where().frame},
                        std::string("cannot calibrate the technical frame (") +
                            segment.technical->typeName() + ", " + describeLocation(segment.where) +
                            "): " + (e.where().item.empty() ? "" : e.where().item + ": ") +
                            e.detail());
        }
        if (!c.technical) c.technical = segment.technical;
        unsigned char flag = FrameOk;
        calcTechnicalPoses(*c.technical, staticTrial, 0, 1, &c.X_GcsLcs, &flag, &c.fitResidual_m);
        if (flag != FrameOk) {
            std::string markers;
            for (const std::string& m : segment.technical->markerNames()) markers += " " + m;
            throw Error(source.at(staticTrial.sourceFile, item),
                        "cannot build the technical frame in " + source.describe() + ": " +
                            describeFrameFlag(flag) + " (markers" + markers + ")");
        }
    }

    StaticPosture posture(model, staticTrial, source, calibration.segments);
    posture.evaluateLandmarks();
    for (const SimTK::Vec3& p : posture.getLandmarks())
        calibration.landmarkValues_m.insert(calibration.landmarkValues_m.end(), {p[0], p[1], p[2]});
    for (size_t s = 0; s < model.segments.size(); ++s) {
        SegmentCalibration& c = calibration.segments[s];
        c.X_GcsAcs = posture.findAnatomicalPose(static_cast<int>(s));
        // A tracked frame is its own technical frame: exactly the identity.
        c.X_LcsAcs = model.segments[s].tracked ? SimTK::Transform() : ~c.X_GcsLcs * c.X_GcsAcs;
    }
    for (size_t l = 0; l < model.landmarks.size(); ++l) {
        const int s = model.landmarks[l].segment;
        if (s < 0) continue;
        calibration.carriedLandmarks.push_back(
            {static_cast<int>(l), s,
             ~calibration.segments[s].X_GcsLcs * posture.getLandmarks()[l]});
    }

    calcStaticAngles(model, calibration);
    return calibration;
}

Calibration makeCalibrationWithoutStatic(const Model& model) {
    const std::string need = model.findStaticTrialNeed();
    if (!need.empty())
        throw Error(ErrorContext{model.sourceFile, 0, "", -1},
                    "the model needs a static trial: " + need);
    Calibration calibration;
    calibration.segments.resize(model.segments.size());
    for (SegmentCalibration& c : calibration.segments) {
        c.X_GcsLcs = c.X_GcsAcs = makeNaNTransform();
        c.X_LcsAcs = SimTK::Transform();
    }
    calibration.landmarkValues_m.assign(3 * model.landmarks.size(), kNaN);
    calcStaticAngles(model, calibration);
    return calibration;
}

}  // namespace jointkin
