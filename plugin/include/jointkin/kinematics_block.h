// A dynamic trial computed block by block, in reused memory: the per-frame
// kernel of calcTrialKinematics(), and the stream that feeds a writer blocks
// of finished frames in order while several threads compute the next ones.
// Metres, radians. Notation: docs/notation.md.
#pragma once

#include <SimTKcommon.h>

#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "jointkin/array_memory.h"
#include "jointkin/kinematics.h"
#include "jointkin/marker_columns.h"

namespace jointkin {

/// Frames [begin, begin + count) of one trial. Every array holds `count`
/// frames; the memory is kept from block to block. The arrays are vectors
/// whose memory comes from the computing thread's huge-page chunks
/// (array_memory.h): a block worker's first block faults a few pages instead
/// of hundreds. Read them as any vector (data(), size(), operator[]).
struct KinematicsBlock {
    long begin = 0;
    long count = 0;
    struct Segment {
        /// NaN where flagged; empty when computed without StreamOptions::storePoses
        ArrayVector<SimTK::Transform> X_GcsAcs;
        ArrayVector<unsigned char> flags;   ///< FrameFlag bits
        ArrayVector<double> fitResidual_m;  ///< NaN where flagged or nothing is fitted
    };
    struct Joint {
        ArrayVector<unsigned char> flags;  ///< JointFlag bits, gimbal bits included
        /// Per angle set, 3 * count values, row-major (frame, column): raw
        /// angles in the convention's principal ranges after
        /// calcKinematicsBlock(), clinical angles (AngleSetDef::angles order,
        /// NaN in invalid frames) after finishKinematicsBlock().
        std::vector<ArrayVector<double>> sets;
    };
    std::vector<Segment> segments;  ///< Model::segments order
    std::vector<Joint> joints;      ///< Model::joints order
    /// Per Calibration::carriedLandmarks entry, 3 * count values, row-major
    /// (frame, x/y/z), metres in Gcs; NaN where the carrier is flagged.
    std::vector<ArrayVector<double>> landmarks;

    /// Working memory of calcKinematicsBlock() (private to the library),
    /// made on first use and kept with the block. A copy of a block shares
    /// it: reset the copy's before computing into both on different threads.
    std::shared_ptr<struct KinematicsWorkspace> workspace;
};

/// X_GcsLcs by `rule` for frames [begin, begin + n) of `trial`, with the
/// rule's flags and fit residuals (TechnicalFrameRule::calcPosesWithResidual).
void calcTechnicalPoses(const TechnicalFrameRule& rule, const MarkerTrial& trial, long begin,
                        long n, SimTK::Transform* X_GcsLcs, unsigned char* flags,
                        double* fitResidual_m);

/// What continuous angle sets carry from one block to the next: per joint and
/// angle set, the last valid frame's raw angles.
struct KinematicsCarry {
    struct Continuity {
        double q[3] = {0, 0, 0};
        bool valid = false;
    };
    std::vector<std::vector<Continuity>> joints;
};

/// Frames [begin, begin + count) of `trial` into `block`: technical frames
/// from the markers with the calibrated rules, X_GcsAcs = X_GcsLcs * X_LcsAcs,
/// the carried landmarks, and per joint the raw angles of R_ProxDist =
/// ~R_GcsProxAcs * R_GcsDistAcs with the flags (gimbal bits judged on the raw
/// angles). Depends on nothing but its arguments, so blocks of one trial can
/// be computed at once on several threads. The trial must hold every marker
/// the model needs (checked by streamTrialKinematics()).
void calcKinematicsBlock(const Model& model, const Calibration& calibration,
                         const MarkerTrial& trial, long begin, long count, KinematicsBlock& block);
/// The same with the markers read a tile at a time from `markers`; without
/// `storePoses` the block's X_GcsAcs stay empty (nothing else changes).
void calcKinematicsBlock(const Model& model, const Calibration& calibration,
                         const MarkerColumnsSource& markers, long begin, long count,
                         KinematicsBlock& block, bool storePoses = true);

/// Turns the raw angles of `block` into clinical ones (sign * q + offset, NaN
/// in invalid frames). Continuous angle sets take, frame by frame, the
/// equivalent angles nearest the last valid frame, which `carry` brings from
/// the previous block. Blocks must pass here in frame order, each once.
void finishKinematicsBlock(const Model& model, KinematicsBlock& block, KinematicsCarry& carry);

/// Valid frames, range and peak of every angle of a trial, gathered block by
/// block (for the summary a run prints): no whole-trial array needed.
struct TrialAngleSummary {
    struct Column {
        double min = 0, max = 0;  ///< radians, over the finite values
        long maxFrame = -1;       ///< first frame of the maximum; -1: no finite value
    };
    struct Joint {
        long validFrames = 0;
        std::vector<std::array<Column, 3>> sets;  ///< per angle set, per column
    };
    long frames = 0;
    std::vector<Joint> joints;  ///< Model::joints order

    /// Takes in a finished block (finishKinematicsBlock), in frame order.
    void add(const KinematicsBlock& block);
};

/// Receives each finished block, in frame order, on one thread at a time.
using BlockSink = std::function<void(const KinematicsBlock& block)>;

/// Every frame of `trial`, block by block: `threads` workers each compute
/// blocks into two buffers of their own, and the blocks are finished and
/// handed to `sink` in frame order (by whichever worker finds the next one
/// ready), so at most 2 x `threads` blocks exist at once whatever the trial's
/// length. The result equals one block of the whole trial exactly (the same
/// operations on every frame, continuity carried across blocks). Throws Error
/// if the trial lacks a marker the model needs, naming file and marker; an
/// exception from `sink` stops the stream and is rethrown here.
void streamTrialKinematics(const Model& model, const Calibration& calibration,
                           const MarkerTrial& trial, const StreamOptions& options,
                           const BlockSink& sink, const ProgressFn& progress = {});
/// The same with the markers read a tile at a time from `markers` (a mapped
/// file, mat_mapped_trial.h): the same doubles give the same results, bit
/// for bit.
void streamTrialKinematics(const Model& model, const Calibration& calibration,
                           const MarkerColumnsSource& markers, const StreamOptions& options,
                           const BlockSink& sink, const ProgressFn& progress = {});

}  // namespace jointkin
