// Calibration on the static trial and joint angles of dynamic trials, after
// the source document (lecture notes "Quantifying Movement", knee angles of a
// vertical jump). Metres, radians. Notation: docs/notation.md.
#pragma once

#include <SimTKcommon.h>

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "jointkin/marker_trial.h"
#include "jointkin/model.h"

namespace jointkin {

/// Per joint, per frame: why its angles are NaN or doubtful. Bit mask.
enum JointFlag : unsigned char {
    JointOk = 0,
    JointProximalInvalid = 1,  ///< proximal segment frame not built
    JointDistalInvalid = 2,    ///< distal segment frame not built
    /// Bit (kJointGimbalBit0 + k): angle set k is within its gimbal margin.
};
constexpr int kJointGimbalBit0 = 2;

/// True when a frame with these JointFlag bits has both segments built, so
/// finite angles (gimbal bits do not count).
constexpr bool isJointValid(unsigned char flags) {
    return (flags & (JointProximalInvalid | JointDistalInvalid)) == 0;
}

/// One segment in the static trial.
struct SegmentCalibration {
    SimTK::Transform X_GcsLcs;  ///< technical frame in the lab, static posture
    SimTK::Transform X_GcsAcs;  ///< anatomical frame in the lab, static posture
    SimTK::Transform X_LcsAcs;  ///< fixed from now on: ~X_GcsLcs * X_GcsAcs
    /// The technical-frame rule dynamic trials use: the model's rule, or the
    /// copy it calibrated on the static trial (TechnicalFrameRule::calibrate).
    /// nullptr means the model's rule.
    std::shared_ptr<const TechnicalFrameRule> technical;
    /// RMS fit residual (m) of the cluster in the static posture; NaN for
    /// rules that fit nothing.
    double fitResidual_m = std::numeric_limits<double>::quiet_NaN();
};

/// A landmark carried by a segment's cluster (LandmarkDef::segment):
/// its position in the segment's technical frame, fixed at calibration.
struct CarriedLandmark {
    int landmark = -1;  ///< index into Model::landmarks
    int segment = -1;   ///< index into Model::segments
    SimTK::Vec3 p_LcsL{0};
};

/// Joint angles of N frames: for each angle set, N x 3 clinical angles
/// (radians, columns in AngleSetDef::angles order), plus per-frame flags.
struct JointAngles {
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> sets;
    std::vector<unsigned char> flags;  ///< JointFlag bits, one per frame
    /// True when frame f has finite angles (both segments built).
    bool isValid(long f) const { return isJointValid(flags[f]); }
};

struct Calibration {
    std::vector<double> landmarkValues_m;      ///< flattened Vec3 per landmark, Gcs
    std::vector<SegmentCalibration> segments;  ///< in Model::segments order
    std::vector<JointAngles> staticAngles;     ///< static posture, one frame
    /// Landmarks with a carrier segment, in Model::landmarks order.
    std::vector<CarriedLandmark> carriedLandmarks;
};

/// Calibrates every segment on a static trial (several frames are reduced
/// by calcStaticMean() first): technical-frame rules are calibrated and the
/// static X_GcsLcs built; landmarks are evaluated in order (an OffsetPoint
/// builds the frame it needs on the way); then every anatomical frame, X_LcsAcs
/// and the carried landmarks' p_LcsL. Throws Error naming the static file and
/// the segment, landmark or marker when a marker is absent or NaN, or a frame
/// degenerate: calibration never proceeds on invented numbers.
Calibration calcCalibration(const Model& model, const MarkerTrial& staticTrial);

/// The calibration of a model that needs no static trial
/// (Model::findStaticTrialNeed() empty): every X_LcsAcs the identity, the
/// static poses, landmarks and static angles NaN (no static posture exists,
/// so the static joint flags say both segments not built). Throws Error
/// naming the model and the reason if the model does need a static trial.
Calibration makeCalibrationWithoutStatic(const Model& model);

/// One segment through a trial. The technical frame is not kept: it is
/// X_GcsLcs = X_GcsAcs * ~X_LcsAcs, with X_LcsAcs fixed by the calibration.
struct SegmentTrack {
    std::vector<SimTK::Transform> X_GcsAcs;  ///< per frame: X_GcsLcs * X_LcsAcs; NaN where flagged
    std::vector<unsigned char> flags;        ///< FrameFlag bits
    /// Per frame, RMS distance (m) between the measured cluster markers and
    /// the fitted cluster (ClusterFitFrame); NaN where the frame is flagged or
    /// the rule fits nothing (ThreeMarkerFrame).
    std::vector<double> fitResidual_m;
};

/// A carried landmark through a trial: p_GcsL = X_GcsLcs * p_LcsL per frame.
struct LandmarkTrack {
    int landmark = -1;        ///< index into Model::landmarks
    int segment = -1;         ///< the carrier, index into Model::segments
    Eigen::Matrix3Xd p_GcsL;  ///< 3 x N, metres; NaN where the carrier is flagged
};

struct TrialKinematics {
    std::vector<SegmentTrack> segments;    ///< Model::segments order
    std::vector<JointAngles> joints;       ///< Model::joints order
    std::vector<LandmarkTrack> landmarks;  ///< Calibration::carriedLandmarks order
};

/// Frames per block unless the caller says otherwise: 4 k frames keep one
/// block's working memory (about 1.5 MB for the knee model: poses, joint
/// rotations, angles) in the caches. Measured on the 2-core target with
/// kernel_benchmark's streamed 1 M-frame case: 6-9 M frames/s at 1-4 k,
/// 5-6 M frames/s at 8-16 k, whose blocks spill to memory.
constexpr long kDefaultBlockFrames = 1 << 12;

/// How a trial is cut into blocks and how many threads compute them
/// (streamTrialKinematics() in kinematics_block.h).
struct StreamOptions {
    long blockFrames = kDefaultBlockFrames;
    int threads = 1;  ///< blocks computed at once; finished blocks still leave in order
    /// Fill KinematicsBlock::Segment::X_GcsAcs; false leaves it empty (for a
    /// writer that leaves the poses out). calcTrialKinematics() always fills it.
    bool storePoses = true;
    /// Called on the caller's thread for each block worker it starts (1 to
    /// threads - 1), just started and waiting for this call to return: a run
    /// places it on a core there (support/core_plan.h). The results are the
    /// same wherever it runs. Must not throw.
    std::function<void(std::thread& worker, int index)> placeWorker = nullptr;
    /// Called on block worker `index` before it takes its first block, on
    /// several workers at once: a run holds it there while other work of the
    /// subject has its core (the trial's digest), so that the worker's blocks
    /// do not take turns with that work while the caller waits for them in
    /// frame order. Must not throw.
    std::function<void(int index)> beforeFirstBlock = nullptr;
};

/// Progress callback: frames done so far, of total.
using ProgressFn = std::function<void(long done, long total)>;

/// Every frame of `trial` into whole-trial arrays (streamTrialKinematics()
/// in kinematics_block.h computes the same without them): X_GcsLcs from the markers (with the
/// calibrated rules), X_GcsAcs, the carried landmarks, and for each joint X_ProxDist =
/// ~X_GcsProxAcs * X_GcsDistAcs and its angles (continuous angle sets carry
/// their state across frames; a flagged frame keeps the last valid one). Throws
/// Error if the trial lacks a marker the model needs (naming file and marker);
/// NaN samples only flag their frames.
TrialKinematics calcTrialKinematics(const Model& model, const Calibration& calibration,
                                    const MarkerTrial& trial, const ProgressFn& progress = {});

/// The same into `result`, reusing its memory (for many trials in a row).
void calcTrialKinematics(const Model& model, const Calibration& calibration,
                         const MarkerTrial& trial, TrialKinematics& result,
                         const ProgressFn& progress = {}, const StreamOptions& options = {});

/// Throws Error naming the trial file and, per marker, the model item that
/// needs it, if `trial` lacks a marker of Model::listDynamicMarkers().
void checkTrialMarkers(const Model& model, const MarkerTrial& trial);

/// Clinical angles of one rotation, per AngleSetDef: sign * q + offset.
SimTK::Vec3 calcClinicalAngles(const SimTK::Rotation& R_ProxDist, const AngleSetDef& set);

}  // namespace jointkin
