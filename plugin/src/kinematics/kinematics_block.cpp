// The per-frame kernel, block by block (kinematics_block.h):
//   X_GcsAcs   = X_GcsLcs * X_LcsAcs           (every segment, every frame)
//   p_GcsL     = X_GcsLcs * p_LcsL             (every carried landmark)
//   R_ProxDist = ~R_GcsProxAcs * R_GcsDistAcs  (every joint, every frame)
// Each block is computed in tiles of frames held as columns (frame_columns.h).
// Notation: docs/notation.md.
#include "jointkin/kinematics_block.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "jointkin/marker_columns.h"
#include "jointkin/sequence_convention.h"
#include "jointkin/three_marker_frame.h"
#include "kinematics/frame_columns.h"
#include "support/core_plan.h"
#include "support/numbers.h"

namespace jointkin {

// Per block, the tile being computed in column form (frame_columns.h).
struct KinematicsWorkspace {
    TriadColumns triad;                  // the markers of a three-marker rule
    PoseColumns X_GcsLcs;                // one segment's technical frames
    std::vector<PoseColumns> X_GcsAcs;   // per segment, when the block keeps poses
    std::vector<PoseColumns> technical;  // per segment's X_GcsLcs, for a lean block
    PoseColumns R_ProxDist;              // one joint (rotation columns only)
    std::vector<SimTK::Transform> X;     // a rule without a column form
    std::vector<SimTK::Mat33> R;         // a convention without a column form
    std::vector<double> scratch;
    std::vector<std::vector<double>> rows;  // markers of a rule without a column form
};

namespace {

// Frames per tile: the columns of a tile stay in the core's cache.
constexpr long kTileFrames = 256;

// Sizes every array of `block` for `count` frames of `model`, keeping memory.
// Without `storePoses` the poses stay empty.
void shapeBlock(const Model& model, const Calibration& calibration, long count, bool storePoses,
                KinematicsBlock& block) {
    const size_t n = static_cast<size_t>(count);
    block.segments.resize(model.segments.size());
    for (KinematicsBlock::Segment& s : block.segments) {
        s.X_GcsAcs.resize(storePoses ? n : 0);
        s.flags.resize(n);
        s.fitResidual_m.resize(n);
    }
    block.joints.resize(model.joints.size());
    for (size_t j = 0; j < model.joints.size(); ++j) {
        KinematicsBlock::Joint& joint = block.joints[j];
        joint.flags.resize(n);
        joint.sets.resize(model.joints[j].angleSets.size());
        for (auto& set : joint.sets) set.resize(3 * n);
    }
    block.landmarks.resize(calibration.carriedLandmarks.size());
    for (auto& p : block.landmarks) p.resize(3 * n);
    if (!block.workspace) block.workspace = std::make_shared<KinematicsWorkspace>();
    block.workspace->X_GcsAcs.resize(model.segments.size());
    block.workspace->technical.resize(model.segments.size());
}

// X_GcsLcs by a rule without a column form: its markers as rows, straight
// from the source when it holds them so, else through ws.rows.
void calcTechnicalPoseRows(const TechnicalFrameRule& rule, const MarkerColumnsSource& markers,
                           long begin, long n, KinematicsWorkspace& ws, SimTK::Transform* X_GcsLcs,
                           unsigned char* flags, double* fitResidual_m) {
    const std::vector<std::string>& names = rule.markerNames();
    std::vector<const double*> rows(names.size());
    ws.rows.resize(names.size());
    for (size_t k = 0; k < names.size(); ++k) {
        const int m = markers.getTrial().findMarker(names[k]);
        rows[k] = markers.findRows(m, begin);
        if (rows[k]) continue;
        ws.triad.resize(n);
        double *x = ws.triad.column(0, 0), *y = ws.triad.column(0, 1), *z = ws.triad.column(0, 2);
        markers.fillColumns(m, begin, n, x, y, z);
        std::vector<double>& p = ws.rows[k];
        p.resize(static_cast<size_t>(3 * n));
        for (long f = 0; f < n; ++f) {
            p[3 * f] = x[f];
            p[3 * f + 1] = y[f];
            p[3 * f + 2] = z[f];
        }
        rows[k] = p.data();
    }
    rule.calcPosesWithResidual(rows.data(), n, X_GcsLcs, flags, fitResidual_m);
}

// X_GcsLcs of frames [begin, begin + n) into ws.X_GcsLcs, with flags and fit
// residuals. The built-in three-marker rule runs on columns; any other rule
// through its calcPosesWithResidual().
void calcTechnicalPoseColumns(const TechnicalFrameRule& rule, const MarkerColumnsSource& markers,
                              long begin, long n, KinematicsWorkspace& ws, unsigned char* flags,
                              double* fitResidual_m) {
    const auto* three = dynamic_cast<const ThreeMarkerFrameRule*>(&rule);
    if (!three) {
        ws.X.resize(static_cast<size_t>(n));
        calcTechnicalPoseRows(rule, markers, begin, n, ws, ws.X.data(), flags, fitResidual_m);
        ws.X_GcsLcs.resize(n);
        loadPoseColumns(ws.X.data(), ws.X_GcsLcs);
        return;
    }
    const std::vector<std::string>& names = rule.markerNames();
    const double sinMinAngle = std::sin(three->getMinAngle());
    int m[3];
    const double* rows[3];
    for (int k = 0; k < 3; ++k) {
        m[k] = markers.getTrial().findMarker(names[k]);
        rows[k] = markers.findRows(m[k], begin);
    }
    if (rows[0] && rows[1] && rows[2]) {
        calcThreeMarkerPoseRows(rows, n, sinMinAngle, ws.triad, ws.X_GcsLcs, flags);
    } else {
        ws.triad.resize(n);
        for (int k = 0; k < 3; ++k)
            markers.fillColumns(m[k], begin, n, ws.triad.column(k, 0), ws.triad.column(k, 1),
                                ws.triad.column(k, 2));
        calcThreeMarkerPoseColumns(ws.triad, sinMinAngle, ws.X_GcsLcs, flags);
    }
    std::fill(fitResidual_m, fitResidual_m + n, kNaN);
}

// Raw angles of ws.R_ProxDist by `convention` into q (3 per frame).
void calcAngleColumns(const AngleConvention& convention, KinematicsWorkspace& ws, double* q) {
    if (const auto* sequence = dynamic_cast<const SequenceConvention*>(&convention)) {
        calcSequenceAngleColumns(ws.R_ProxDist, sequence->getSequence(), q, ws.scratch);
        return;
    }
    const long n = ws.R_ProxDist.n;
    ws.R.resize(static_cast<size_t>(n));
    for (long f = 0; f < n; ++f)
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) ws.R[f](i, j) = ws.R_ProxDist.R(i, j)[f];
    convention.calcAngles(ws.R.data(), static_cast<size_t>(n), q, ws.scratch);
}

// Sets `bit` in the flags of the valid frames whose raw angles q lie within
// `margin_rad` of the convention's singularity. A sequence's test runs
// inline in one loop, without a virtual call per frame.
void flagNearSingularities(const AngleConvention& convention, const double* q, long n,
                           double margin_rad, unsigned char bit, unsigned char* flags) {
    if (const auto* sequence = dynamic_cast<const SequenceConvention*>(&convention)) {
        const bool euler = sequence->getSequence().isEuler();
        for (long f = 0; f < n; ++f) {
            const bool near = isNearGimbalLock(q[3 * f + 1], euler, margin_rad);
            if (isJointValid(flags[f]) && near) flags[f] |= bit;
        }
        return;
    }
    for (long f = 0; f < n; ++f)
        if (isJointValid(flags[f]) && convention.isNearSingularity(q + 3 * f, margin_rad))
            flags[f] |= bit;
}

// Frames [begin, begin + n) of the block, which starts at block.begin.
// Without `storePoses` (a lean block) each joint's R_ProxDist comes from the
// two technical frames, X_GcsAcs held in registers only.
void calcKinematicsTile(const Model& model, const Calibration& calibration,
                        const MarkerColumnsSource& markers, long begin, long n, bool storePoses,
                        KinematicsBlock& block) {
    KinematicsWorkspace& ws = *block.workspace;
    const long t = begin - block.begin;  // the tile's first frame in the block
    const bool lean = !storePoses;
    for (size_t s = 0; s < model.segments.size(); ++s) {
        KinematicsBlock::Segment& segment = block.segments[s];
        const SegmentCalibration& c = calibration.segments[s];
        calcTechnicalPoseColumns(c.technical ? *c.technical : *model.segments[s].technical, markers,
                                 begin, n, ws, segment.flags.data() + t,
                                 segment.fitResidual_m.data() + t);
        if (!lean) {
            composePoseColumns(ws.X_GcsLcs, c.X_LcsAcs, ws.X_GcsAcs[s]);
            storePoseColumns(ws.X_GcsAcs[s], segment.X_GcsAcs.data() + t);
        }
        for (size_t l = 0; l < calibration.carriedLandmarks.size(); ++l) {
            const CarriedLandmark& carried = calibration.carriedLandmarks[l];
            if (carried.segment != static_cast<int>(s)) continue;
            calcPointRows(ws.X_GcsLcs, carried.p_LcsL, block.landmarks[l].data() + 3 * t);
        }
        if (lean) std::swap(ws.X_GcsLcs, ws.technical[s]);  // buffers trade places, no copy
    }
    for (size_t j = 0; j < model.joints.size(); ++j) {
        const JointDef& def = model.joints[j];
        const unsigned char* prox = block.segments[def.proximal].flags.data() + t;
        const unsigned char* dist = block.segments[def.distal].flags.data() + t;
        unsigned char* flags = block.joints[j].flags.data() + t;
        for (long f = 0; f < n; ++f) {
            unsigned char flag = JointOk;
            if (prox[f] != FrameOk) flag |= JointProximalInvalid;
            if (dist[f] != FrameOk) flag |= JointDistalInvalid;
            flags[f] = flag;
        }
        if (lean)
            calcRelativeRotationFromTechnicalColumns(
                ws.technical[def.proximal], calibration.segments[def.proximal].X_LcsAcs.R(),
                ws.technical[def.distal], calibration.segments[def.distal].X_LcsAcs.R(),
                ws.R_ProxDist);
        else
            calcRelativeRotationColumns(ws.X_GcsAcs[def.proximal], ws.X_GcsAcs[def.distal],
                                        ws.R_ProxDist);
        for (size_t k = 0; k < def.angleSets.size(); ++k) {
            const AngleSetDef& set = def.angleSets[k];
            double* q = block.joints[j].sets[k].data() + 3 * t;
            calcAngleColumns(*set.convention, ws, q);
            flagNearSingularities(*set.convention, q, n, set.gimbalMargin_rad,
                                  static_cast<unsigned char>(1u << (kJointGimbalBit0 + k)), flags);
        }
    }
}

}  // namespace

void calcTechnicalPoses(const TechnicalFrameRule& rule, const MarkerTrial& trial, long begin,
                        long n, SimTK::Transform* X_GcsLcs, unsigned char* flags,
                        double* fitResidual_m) {
    KinematicsWorkspace unused;  // a MarkerTrial hands out its rows directly
    calcTechnicalPoseRows(rule, MarkerTrialColumns(trial), begin, n, unused, X_GcsLcs, flags,
                          fitResidual_m);
}

void calcKinematicsBlock(const Model& model, const Calibration& calibration,
                         const MarkerColumnsSource& markers, long begin, long count,
                         KinematicsBlock& block, bool storePoses) {
    shapeBlock(model, calibration, count, storePoses, block);
    block.begin = begin;
    block.count = count;
    for (long tile = begin; tile < begin + count; tile += kTileFrames)
        calcKinematicsTile(model, calibration, markers, tile,
                           std::min(kTileFrames, begin + count - tile), storePoses, block);
}

void calcKinematicsBlock(const Model& model, const Calibration& calibration,
                         const MarkerTrial& trial, long begin, long count, KinematicsBlock& block) {
    calcKinematicsBlock(model, calibration, MarkerTrialColumns(trial), begin, count, block);
}

namespace {

// sign * raw + offset per clinical angle, NaN in invalid frames, in one
// branch-free loop (finishKinematicsBlock() runs in frame order, on one
// thread at a time).
void applyClinicalAngles(const AngleSetDef& set, const unsigned char* flags, long n, double* q) {
    const int r0 = set.angles[0].rotation, r1 = set.angles[1].rotation, r2 = set.angles[2].rotation;
    const double s0 = set.angles[0].sign, s1 = set.angles[1].sign, s2 = set.angles[2].sign;
    const double o0 = set.angles[0].offset_rad, o1 = set.angles[1].offset_rad,
                 o2 = set.angles[2].offset_rad;
    for (long f = 0; f < n; ++f) {
        double* qf = q + 3 * f;
        const bool valid = isJointValid(flags[f]);
        const double a = s0 * qf[r0] + o0, b = s1 * qf[r1] + o1, c = s2 * qf[r2] + o2;
        qf[0] = valid ? a : kNaN;
        qf[1] = valid ? b : kNaN;
        qf[2] = valid ? c : kNaN;
    }
}

}  // namespace

void finishKinematicsBlock(const Model& model, KinematicsBlock& block, KinematicsCarry& carry) {
    carry.joints.resize(model.joints.size());
    for (size_t j = 0; j < model.joints.size(); ++j) {
        const JointDef& def = model.joints[j];
        KinematicsBlock::Joint& joint = block.joints[j];
        carry.joints[j].resize(def.angleSets.size());
        for (size_t k = 0; k < def.angleSets.size(); ++k) {
            const AngleSetDef& set = def.angleSets[k];
            KinematicsCarry::Continuity& continuity = carry.joints[j][k];
            double* q = joint.sets[k].data();
            // A continuous set first takes, in its valid frames, the raw
            // angles nearest the last valid frame's.
            for (long f = 0; set.continuous && f < block.count; ++f) {
                if (!isJointValid(joint.flags[f])) continue;
                double* qf = q + 3 * f;
                if (continuity.valid) {
                    double nearest[3];
                    set.convention->calcNearestEquivalent(qf, continuity.q, nearest);
                    std::copy(nearest, nearest + 3, qf);
                }
                std::copy(qf, qf + 3, continuity.q);
                continuity.valid = true;
            }
            applyClinicalAngles(set, joint.flags.data(), block.count, q);
        }
    }
}

namespace {

// Index f of the first v[3 * f] equal to x, which must be one of them.
long findFirstEqual(const double* v, double x) {
    long f = 0;
    while (v[3 * f] != x) ++f;
    return f;
}

}  // namespace

void TrialAngleSummary::add(const KinematicsBlock& block) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    constexpr double kMax = std::numeric_limits<double>::max();
    joints.resize(block.joints.size());
    for (size_t j = 0; j < block.joints.size(); ++j) {
        const KinematicsBlock::Joint& from = block.joints[j];
        Joint& to = joints[j];
        to.sets.resize(from.sets.size());
        for (long f = 0; f < block.count; ++f)
            to.validFrames += isJointValid(from.flags[f]) ? 1 : 0;
        for (size_t k = 0; k < from.sets.size(); ++k) {
            // The block's range of each column over its finite values in one
            // branch-free pass over the set, then the first frame holding each
            // new extreme: the values a frame-by-frame scan keeps (the first
            // of equal ones).
            const double* v = from.sets[k].data();
            double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
            for (long f = 0; f < block.count; ++f)
                for (int c = 0; c < 3; ++c) {
                    const double x = v[3 * f + c];
                    const bool finite = std::abs(x) <= kMax;
                    lo[c] = finite && x < lo[c] ? x : lo[c];
                    hi[c] = finite && x > hi[c] ? x : hi[c];
                }
            for (int c = 0; c < 3; ++c) {
                if (lo[c] > hi[c]) continue;  // no finite value
                Column& column = to.sets[k][c];
                const bool first = column.maxFrame < 0;
                if (first || lo[c] < column.min)
                    column.min = v[3 * findFirstEqual(v + c, lo[c]) + c];
                if (first || hi[c] > column.max) {
                    const long f = findFirstEqual(v + c, hi[c]);
                    column.max = v[3 * f + c];
                    column.maxFrame = block.begin + f;
                }
            }
        }
    }
    frames += block.count;
}

namespace {

// A thread's two blocks, kept from trial to trial: a batch of short trials
// would otherwise allocate and initialise a block's memory for each one.
// A function-local thread_local is made (and its destructor registered) by
// a thread that passes its declaration, so every thread asks for its own
// here: a worker that named one declared in its caller's frame reached it
// unconstructed and never freed its memory when it ended.
KinematicsBlock* findThreadBlocks() {
    static thread_local KinematicsBlock blocks[2];
    return blocks;
}

}  // namespace

void streamTrialKinematics(const Model& model, const Calibration& calibration,
                           const MarkerTrial& trial, const StreamOptions& options,
                           const BlockSink& sink, const ProgressFn& progress) {
    streamTrialKinematics(model, calibration, MarkerTrialColumns(trial), options, sink, progress);
}

void streamTrialKinematics(const Model& model, const Calibration& calibration,
                           const MarkerColumnsSource& markers, const StreamOptions& options,
                           const BlockSink& sink, const ProgressFn& progress) {
    checkTrialMarkers(model, markers.getTrial());
    const long n = markers.frameCount();
    const long size = std::max(1L, options.blockFrames);
    const long blocks = (n + size - 1) / size;
    const int threads = static_cast<int>(std::max(1L, std::min<long>(options.threads, blocks)));
    KinematicsCarry carry;
    // One block on a single thread; a worker of several alternates two (below).
    if (threads <= 1) {
        KinematicsBlock& block = findThreadBlocks()[0];
        for (long b = 0; b < blocks; ++b) {
            const long begin = b * size;
            calcKinematicsBlock(model, calibration, markers, begin, std::min(size, n - begin),
                                block, options.storePoses);
            finishKinematicsBlock(model, block, carry);
            sink(block);
            if (progress) progress(block.begin + block.count, n);
        }
        return;
    }

    // Blocks leave in frame order, and no worker waits for a turn. Each
    // worker computes into one of its two buffers and leaves the block with
    // the ready ones; whoever finds the next block to finish among them
    // finishes and hands on it and every ready block after it, unlocked (it
    // is the only one doing so), while the others compute. When each worker
    // had one buffer and finished its own block in its turn, the two workers
    // of a 1 M-frame run waited 5-13 and 23-28 ms of about 90 for it.
    struct Ready {
        KinematicsBlock* block;
        bool* pending;  // its worker's flag for that buffer
    };
    long next = 0;  // the next block to compute, under `mutex`
    std::mutex mutex;
    std::condition_variable changed;
    std::map<long, Ready> ready;  // computed, not yet finished
    long finishing = 0;           // the next block to finish
    bool draining = false;        // a worker is finishing blocks
    bool failed = false;
    std::exception_ptr failure;
    auto fail = [&](std::exception_ptr e) {  // with `mutex` held
        if (!failure) failure = e;
        failed = true;
        changed.notify_all();
    };
    auto work = [&] {
        KinematicsBlock* const buffers = findThreadBlocks();
        bool pending[2] = {false, false};  // under `mutex`
        std::unique_lock<std::mutex> lock(mutex);
        for (;;) {
            changed.wait(lock, [&] { return failed || !pending[0] || !pending[1]; });
            const long b = next++;
            if (failed || b >= blocks) break;
            const int k = pending[0] ? 1 : 0;
            lock.unlock();
            const long begin = b * size;
            std::exception_ptr error;
            try {
                calcKinematicsBlock(model, calibration, markers, begin, std::min(size, n - begin),
                                    buffers[k], options.storePoses);
            } catch (...) {
                error = std::current_exception();
            }
            lock.lock();
            if (error) fail(error);
            if (failed) break;
            pending[k] = true;
            ready[b] = {&buffers[k], &pending[k]};
            if (draining) continue;  // the worker finishing blocks takes this one too
            draining = true;
            for (auto it = ready.find(finishing); !failed && it != ready.end();
                 it = ready.find(finishing)) {
                const Ready done = it->second;
                ready.erase(it);
                lock.unlock();
                try {
                    finishKinematicsBlock(model, *done.block, carry);
                    sink(*done.block);
                    if (progress) progress(done.block->begin + done.block->count, n);
                } catch (...) {
                    error = std::current_exception();
                }
                lock.lock();
                if (error) fail(error);
                *done.pending = false;
                ++finishing;
                changed.notify_all();
            }
            draining = false;
            changed.notify_all();
        }
        // This thread's buffers go with it: it waits until none is waiting
        // to be finished, or, once the run has failed, until no worker is
        // finishing a block (which may be one of them).
        changed.wait(lock, [&] { return (!pending[0] && !pending[1]) || (failed && !draining); });
    };
    std::vector<std::thread> pool;
    // A worker to be placed waits until it is: placed after it had ended,
    // its thread id would be gone and the call would place the caller.
    std::mutex placing;
    std::condition_variable placedChanged;
    int placed = 0;  // workers 1..placed are placed, under `placing`
    for (int t = 1; t < threads; ++t) {
        pool.emplace_back([&, t] {
            nameThisThread("jk-block" + std::to_string(t));
            if (options.placeWorker) {
                std::unique_lock<std::mutex> lock(placing);
                placedChanged.wait(lock, [&] { return placed >= t; });
            }
            if (options.beforeFirstBlock) options.beforeFirstBlock(t);
            work();
        });
        if (options.placeWorker) {
            options.placeWorker(pool.back(), t);
            {
                std::lock_guard<std::mutex> lock(placing);
                placed = t;
            }
            placedChanged.notify_all();
        }
    }
    work();
    for (std::thread& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
}

void calcTrialKinematics(const Model& model, const Calibration& calibration,
                         const MarkerTrial& trial, TrialKinematics& result,
                         const ProgressFn& progress, const StreamOptions& options) {
    StreamOptions withPoses = options;  // the result holds every pose
    withPoses.storePoses = true;
    const long n = trial.frameCount();
    result.segments.resize(model.segments.size());
    for (SegmentTrack& track : result.segments) {
        track.X_GcsAcs.resize(n);
        track.flags.resize(n);
        track.fitResidual_m.resize(n);
    }
    result.landmarks.resize(calibration.carriedLandmarks.size());
    for (size_t l = 0; l < calibration.carriedLandmarks.size(); ++l) {
        result.landmarks[l].landmark = calibration.carriedLandmarks[l].landmark;
        result.landmarks[l].segment = calibration.carriedLandmarks[l].segment;
        result.landmarks[l].p_GcsL.resize(3, n);
    }
    result.joints.resize(model.joints.size());
    for (size_t j = 0; j < model.joints.size(); ++j) {
        JointAngles& angles = result.joints[j];
        angles.sets.resize(model.joints[j].angleSets.size());
        for (auto& set : angles.sets) set.resize(n, 3);
        angles.flags.resize(n);
    }
    streamTrialKinematics(
        model, calibration, trial, withPoses,
        [&](const KinematicsBlock& block) {
            const long begin = block.begin, count = block.count;
            for (size_t s = 0; s < block.segments.size(); ++s) {
                const KinematicsBlock::Segment& from = block.segments[s];
                SegmentTrack& to = result.segments[s];
                std::copy_n(from.X_GcsAcs.begin(), count, to.X_GcsAcs.begin() + begin);
                std::copy_n(from.flags.begin(), count, to.flags.begin() + begin);
                std::copy_n(from.fitResidual_m.begin(), count, to.fitResidual_m.begin() + begin);
            }
            for (size_t l = 0; l < block.landmarks.size(); ++l)
                std::copy_n(block.landmarks[l].begin(), 3 * count,
                            result.landmarks[l].p_GcsL.data() + 3 * begin);
            for (size_t j = 0; j < block.joints.size(); ++j) {
                const KinematicsBlock::Joint& from = block.joints[j];
                JointAngles& to = result.joints[j];
                std::copy_n(from.flags.begin(), count, to.flags.begin() + begin);
                for (size_t k = 0; k < from.sets.size(); ++k)
                    std::copy_n(from.sets[k].begin(), 3 * count, to.sets[k].data() + 3 * begin);
            }
        },
        progress);
}

TrialKinematics calcTrialKinematics(const Model& model, const Calibration& calibration,
                                    const MarkerTrial& trial, const ProgressFn& progress) {
    TrialKinematics result;
    calcTrialKinematics(model, calibration, trial, result, progress);
    return result;
}

}  // namespace jointkin
