// The per-frame kernel, block by block (kinematics_block.h):
//   X_GcsAcs   = X_GcsLcs * X_LcsAcs           (every segment, every frame)
//   p_GcsL     = X_GcsLcs * p_LcsL             (every carried landmark)
//   R_ProxDist = ~R_GcsProxAcs * R_GcsDistAcs  (every joint, every frame)
// Notation: docs/notation.md.
#include "jointkin/kinematics_block.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "support/numbers.h"

namespace jointkin {
namespace {

// Sizes every array of `block` for `count` frames of `model`, keeping memory.
void shapeBlock(const Model& model, const Calibration& calibration, long count,
                KinematicsBlock& block) {
    const size_t n = static_cast<size_t>(count);
    block.segments.resize(model.segments.size());
    for (KinematicsBlock::Segment& s : block.segments) {
        s.X_GcsAcs.resize(n);
        s.flags.resize(n);
        s.fitResidual_m.resize(n);
    }
    block.joints.resize(model.joints.size());
    for (size_t j = 0; j < model.joints.size(); ++j) {
        KinematicsBlock::Joint& joint = block.joints[j];
        joint.flags.resize(n);
        joint.sets.resize(model.joints[j].angleSets.size());
        for (std::vector<double>& set : joint.sets) set.resize(3 * n);
    }
    block.landmarks.resize(calibration.carriedLandmarks.size());
    for (std::vector<double>& p : block.landmarks) p.resize(3 * n);
    block.X_GcsLcs.resize(n);
    block.R_ProxDist.resize(n);
}

}  // namespace

void calcTechnicalPoses(const TechnicalFrameRule& rule, const MarkerTrial& trial, long begin,
                        long n, SimTK::Transform* X_GcsLcs, unsigned char* flags,
                        double* fitResidual_m) {
    const std::vector<std::string>& names = rule.markerNames();
    std::vector<const double*> markers(names.size());
    for (size_t k = 0; k < names.size(); ++k)
        markers[k] = trial.positions[trial.findMarker(names[k])].data() + 3 * begin;
    rule.calcPosesWithResidual(markers.data(), n, X_GcsLcs, flags, fitResidual_m);
}

void calcKinematicsBlock(const Model& model, const Calibration& calibration,
                         const MarkerTrial& trial, long begin, long count, KinematicsBlock& block) {
    shapeBlock(model, calibration, count, block);
    block.begin = begin;
    block.count = count;
    for (size_t s = 0; s < model.segments.size(); ++s) {
        KinematicsBlock::Segment& segment = block.segments[s];
        const SegmentCalibration& c = calibration.segments[s];
        calcTechnicalPoses(c.technical ? *c.technical : *model.segments[s].technical, trial, begin,
                           count, block.X_GcsLcs.data(), segment.flags.data(),
                           segment.fitResidual_m.data());
        for (long f = 0; f < count; ++f) segment.X_GcsAcs[f] = block.X_GcsLcs[f] * c.X_LcsAcs;
        for (size_t l = 0; l < calibration.carriedLandmarks.size(); ++l) {
            const CarriedLandmark& carried = calibration.carriedLandmarks[l];
            if (carried.segment != static_cast<int>(s)) continue;
            double* p_GcsL = block.landmarks[l].data();
            for (long f = 0; f < count; ++f) {
                const SimTK::Vec3 p = block.X_GcsLcs[f] * carried.p_LcsL;  // NaN pose: NaN point
                p_GcsL[3 * f] = p[0];
                p_GcsL[3 * f + 1] = p[1];
                p_GcsL[3 * f + 2] = p[2];
            }
        }
    }
    for (size_t j = 0; j < model.joints.size(); ++j) {
        const JointDef& def = model.joints[j];
        const KinematicsBlock::Segment& prox = block.segments[def.proximal];
        const KinematicsBlock::Segment& dist = block.segments[def.distal];
        KinematicsBlock::Joint& joint = block.joints[j];
        for (long f = 0; f < count; ++f) {
            unsigned char flag = JointOk;
            if (prox.flags[f] != FrameOk) flag |= JointProximalInvalid;
            if (dist.flags[f] != FrameOk) flag |= JointDistalInvalid;
            joint.flags[f] = flag;
            block.R_ProxDist[f] = (~prox.X_GcsAcs[f].R() * dist.X_GcsAcs[f].R()).asMat33();
        }
        for (size_t k = 0; k < def.angleSets.size(); ++k) {
            const AngleSetDef& set = def.angleSets[k];
            double* q = joint.sets[k].data();
            set.convention->calcAngles(block.R_ProxDist.data(), static_cast<size_t>(count), q,
                                       block.scratch);
            const auto gimbalBit = static_cast<unsigned char>(1u << (kJointGimbalBit0 + k));
            for (long f = 0; f < count; ++f)
                if (isJointValid(joint.flags[f]) &&
                    set.convention->isNearSingularity(q + 3 * f, set.gimbalMargin_rad))
                    joint.flags[f] |= gimbalBit;
        }
    }
}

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
            for (long f = 0; f < block.count; ++f) {
                double* qf = q + 3 * f;
                if (!isJointValid(joint.flags[f])) {
                    std::fill(qf, qf + 3, kNaN);
                    continue;
                }
                if (set.continuous) {
                    if (continuity.valid) {
                        double nearest[3];
                        set.convention->calcNearestEquivalent(qf, continuity.q, nearest);
                        std::copy(nearest, nearest + 3, qf);
                    }
                    std::copy(qf, qf + 3, continuity.q);
                    continuity.valid = true;
                }
                const double raw[3] = {qf[0], qf[1], qf[2]};
                for (int c = 0; c < 3; ++c) {
                    const AngleDef& a = set.angles[c];
                    qf[c] = a.sign * raw[a.rotation] + a.offset_rad;
                }
            }
        }
    }
}

void TrialAngleSummary::add(const KinematicsBlock& block) {
    joints.resize(block.joints.size());
    for (size_t j = 0; j < block.joints.size(); ++j) {
        const KinematicsBlock::Joint& from = block.joints[j];
        Joint& to = joints[j];
        to.sets.resize(from.sets.size());
        for (long f = 0; f < block.count; ++f)
            to.validFrames += isJointValid(from.flags[f]) ? 1 : 0;
        for (size_t k = 0; k < from.sets.size(); ++k)
            for (int c = 0; c < 3; ++c) {
                Column& column = to.sets[k][c];
                for (long f = 0; f < block.count; ++f) {
                    const double v = from.sets[k][3 * f + c];
                    if (!std::isfinite(v)) continue;
                    if (column.maxFrame < 0) {
                        column.min = column.max = v;
                        column.maxFrame = block.begin + f;
                        continue;
                    }
                    column.min = std::min(column.min, v);
                    if (v > column.max) column.max = v, column.maxFrame = block.begin + f;
                }
            }
    }
    frames += block.count;
}

void streamTrialKinematics(const Model& model, const Calibration& calibration,
                           const MarkerTrial& trial, const StreamOptions& options,
                           const BlockSink& sink, const ProgressFn& progress) {
    checkTrialMarkers(model, trial);
    const long n = trial.frameCount();
    const long size = std::max(1L, options.blockFrames);
    const long blocks = (n + size - 1) / size;
    const int threads = static_cast<int>(std::max(1L, std::min<long>(options.threads, blocks)));
    KinematicsCarry carry;
    if (threads <= 1) {
        // Kept per thread from trial to trial: a batch of short trials would
        // otherwise allocate and initialise a block's memory for each one.
        static thread_local KinematicsBlock block;
        for (long b = 0; b < blocks; ++b) {
            const long begin = b * size;
            calcKinematicsBlock(model, calibration, trial, begin, std::min(size, n - begin), block);
            finishKinematicsBlock(model, block, carry);
            sink(block);
            if (progress) progress(block.begin + block.count, n);
        }
        return;
    }

    // Each worker takes the next block, computes it, then waits for its turn
    // to finish it and hand it on: blocks leave in frame order.
    std::atomic<long> next{0};
    std::mutex mutex;
    std::condition_variable turn;
    long finishing = 0;  // the block whose turn it is
    std::exception_ptr failure;
    auto work = [&] {
        static thread_local KinematicsBlock block;
        for (;;) {
            const long b = next.fetch_add(1);
            if (b >= blocks) return;
            {
                std::lock_guard<std::mutex> lock(mutex);
                if (failure) return;
            }
            const long begin = b * size;
            try {
                calcKinematicsBlock(model, calibration, trial, begin, std::min(size, n - begin),
                                    block);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex);
                if (!failure) failure = std::current_exception();
                turn.notify_all();
                return;
            }
            std::unique_lock<std::mutex> lock(mutex);
            turn.wait(lock, [&] { return finishing == b || failure; });
            if (failure) return;
            try {
                finishKinematicsBlock(model, block, carry);
                sink(block);
                if (progress) progress(block.begin + block.count, n);
            } catch (...) {
                failure = std::current_exception();
            }
            ++finishing;
            turn.notify_all();
            if (failure) return;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
}

void calcTrialKinematics(const Model& model, const Calibration& calibration,
                         const MarkerTrial& trial, TrialKinematics& result,
                         const ProgressFn& progress, const StreamOptions& options) {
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
        model, calibration, trial, options,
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
