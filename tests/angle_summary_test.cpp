// TrialAngleSummary against its definition, computed here over the whole
// trial at once: valid frames; per angle the minimum and maximum of the
// finite values (NaN and infinities left out) and the first frame of the
// maximum, gathered block by block with ties and extremes across blocks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "jointkin/kinematics_block.h"

namespace {

using jointkin::KinematicsBlock;
using jointkin::TrialAngleSummary;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(TrialAngleSummary, EqualsTheDefinitionOverTheWholeTrial) {
    // Values on a coarse grid, so that the extremes repeat within and across
    // blocks; NaN, +-inf and zeros of both signs among them.
    constexpr long kFrames = 5000;
    std::mt19937_64 rng(7);
    std::uniform_int_distribution<int> pick(-20, 20);
    std::vector<double> q(3 * kFrames);
    std::vector<unsigned char> flags(kFrames);
    for (long f = 0; f < kFrames; ++f) {
        flags[f] = pick(rng) > 15 ? 1 : 0;  // a JointFlag bit: invalid
        for (int c = 0; c < 3; ++c) {
            const int r = pick(rng);
            q[3 * f + c] = r == 20    ? kInf
                           : r == -20 ? -kInf
                           : r == 19  ? kNaN
                           : r == 0   ? -0.0
                                      : 0.1 * r;
        }
    }
    for (long f = 0; f < 1700; ++f) q[3 * f + 2] = kNaN;  // column 2: the first blocks have none
    for (long size : {1L, 7L, 1024L, kFrames}) {
        TrialAngleSummary summary;
        KinematicsBlock block;
        block.joints.resize(1);
        block.joints[0].sets.resize(1);
        for (long begin = 0; begin < kFrames; begin += size) {
            block.begin = begin;
            block.count = std::min(size, kFrames - begin);
            block.joints[0].flags.assign(flags.begin() + begin,
                                         flags.begin() + begin + block.count);
            block.joints[0].sets[0].assign(q.begin() + 3 * begin,
                                           q.begin() + 3 * (begin + block.count));
            summary.add(block);
        }
        ASSERT_EQ(summary.frames, kFrames);
        EXPECT_EQ(summary.joints[0].validFrames, std::count(flags.begin(), flags.end(), 0));
        for (int c = 0; c < 3; ++c) {
            double lo = kInf, hi = -kInf;
            long at = -1;
            for (long f = 0; f < kFrames; ++f) {
                const double v = q[3 * f + c];
                if (!std::isfinite(v)) continue;
                lo = std::min(lo, v);
                if (v > hi) hi = v, at = f;
            }
            const TrialAngleSummary::Column& column = summary.joints[0].sets[0][c];
            EXPECT_EQ(column.min, lo) << "blocks of " << size << ", column " << c;
            EXPECT_EQ(column.max, hi) << "blocks of " << size << ", column " << c;
            EXPECT_EQ(column.maxFrame, at) << "blocks of " << size << ", column " << c;
        }
    }
}

}  // namespace
