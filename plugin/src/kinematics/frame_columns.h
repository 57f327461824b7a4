// The per-frame kernel column by column (private to the library): a tile of
// frames held as structure-of-arrays columns, one contiguous array per
// coordinate, so that each step below is one loop over frames that the
// compiler vectorises. Every function does, per frame, the same floating-point
// operations in the same order as the per-frame expression it stands for
// (frames.cpp, kinematics_block.cpp, rotation_sequence.cpp), so a result
// equals the scalar path's to the bit. Metres, radians. Notation:
// docs/notation.md.
#pragma once

#include <SimTKcommon.h>

#include <cstddef>
#include <vector>

#include "jointkin/array_memory.h"
#include "jointkin/rotation_sequence.h"
#include "kinematics/frame_columns_avx2.h"

namespace jointkin {

/// Shortest marker-to-marker edge a frame may be built from, metres.
constexpr double kMinEdge_m = 1e-9;

/// Distance, in doubles, between the starts of two columns of a tile of n
/// frames: n rounded up to a cache line, plus one line. Columns a power of two
/// apart (n = 1024 is 8 KB) would all fall in the same sets of the L1 cache
/// and alias each other's stores every 4 KB; a loop that reads and writes a
/// dozen of them then ran at half speed (docs/data-path.md).
constexpr long calcColumnStride(long n) {
    return (n + 7) / 8 * 8 + 8;
}

/// Poses of a tile of n frames as columns: element (i, j) of R in
/// column 3 * i + j, then p's x, y, z in columns 9, 10, 11; column c holds
/// n values starting at column(c) = data() + c * stride.
struct PoseColumns {
    static constexpr int kColumns = 12;
    long n = 0;
    long stride = 0;             ///< calcColumnStride(n)
    ArrayVector<double> values;  ///< kColumns * stride

    void resize(long frames) {
        n = frames;
        stride = calcColumnStride(frames);
        values.resize(static_cast<size_t>(kColumns * stride));
    }
    double* column(int c) { return values.data() + c * stride; }
    const double* column(int c) const { return values.data() + c * stride; }
    double* R(int i, int j) { return column(3 * i + j); }
    const double* R(int i, int j) const { return column(3 * i + j); }
    double* p(int i) { return column(9 + i); }
    const double* p(int i) const { return column(9 + i); }
};

/// Three marker positions of a tile as columns: marker k's coordinate c is
/// column 3 * k + c, n values each, calcColumnStride(n) apart.
struct TriadColumns {
    long n = 0;
    long stride = 0;
    ArrayVector<double> values;  ///< 9 * stride
    ArrayVector<double> built;   ///< working memory: 1 where a frame could be built, else 0

    void resize(long frames) {
        n = frames;
        stride = calcColumnStride(frames);
        values.resize(static_cast<size_t>(9 * stride));
        built.resize(static_cast<size_t>(frames));
    }
    double* column(int marker, int c) { return values.data() + (3 * marker + c) * stride; }
    const double* column(int marker, int c) const {
        return values.data() + (3 * marker + c) * stride;
    }
};

/// The three-marker rule of calcThreeMarkerFrameSine() (frames.h) on every
/// frame of a tile: markers 0, 1, 2 of `triad` are origin, axis and plane.
/// Fills X_GcsLcs and a FrameFlag per frame; a frame that is not FrameOk gets
/// a NaN pose.
void calcThreeMarkerPoseColumns(TriadColumns& triad, double sinMinAngle, PoseColumns& X_GcsLcs,
                                unsigned char* flags);

/// The same on n frames of markers held as rows: rows[k][3 * f + c] is
/// coordinate c of frame f of the origin (k = 0), axis (1) and plane (2)
/// marker. Reading them where they are saves copying them into columns, so
/// the loop's arithmetic overlaps the wait for memory. `triad` is working
/// memory. The poses and flags equal calcThreeMarkerPoseColumns()'s to the bit.
void calcThreeMarkerPoseRows(const double* const rows[3], long n, double sinMinAngle,
                             TriadColumns& triad, PoseColumns& X_GcsLcs, unsigned char* flags);

/// X_GcsAcs = X_GcsLcs * X_LcsAcs for every frame (Simbody's Transform
/// compose: R_GcsLcs * R_LcsAcs, p_GcsLcs + R_GcsLcs * p_LcsAcs).
void composePoseColumns(const PoseColumns& X_GcsLcs, const SimTK::Transform& X_LcsAcs,
                        PoseColumns& X_GcsAcs);

/// p_GcsL = X_GcsLcs * p_LcsL for every frame, written row-major (frame,
/// x/y/z) to p_GcsL[3 * f + c].
void calcPointRows(const PoseColumns& X_GcsLcs, const SimTK::Vec3& p_LcsL, double* p_GcsL);

/// R_ProxDist = ~R_GcsProx * R_GcsDist for every frame, into the rotation
/// columns of `R_ProxDist` (its p columns are left as they are).
void calcRelativeRotationColumns(const PoseColumns& X_GcsProx, const PoseColumns& X_GcsDist,
                                 PoseColumns& R_ProxDist);

/// calcRelativeRotationColumns() of the two segments' X_GcsAcs = X_GcsLcs *
/// X_LcsAcs (composePoseColumns()), without storing them: the same operations
/// in the same order, so the same bits, with a fifth of the loads and stores.
/// For lean blocks, which keep no X_GcsAcs.
void calcRelativeRotationFromTechnicalColumns(const PoseColumns& X_GcsLcsProx,
                                              const SimTK::Rotation& R_LcsAcsProx,
                                              const PoseColumns& X_GcsLcsDist,
                                              const SimTK::Rotation& R_LcsAcsDist,
                                              PoseColumns& R_ProxDist);

/// calcSequenceAnglesBatch() (rotation_sequence.h) on the rotation columns of
/// `R_PD`: q[3 * f + k] is angle k of frame f. `scratch` is working memory.
void calcSequenceAngleColumns(const PoseColumns& R_PD, const RotationSequence& sequence, double* q,
                              std::vector<double>& scratch);

/// Copies between the column form and Simbody transforms, frame f of the
/// tile to/from X[f].
void storePoseColumns(const PoseColumns& columns, SimTK::Transform* X);
void loadPoseColumns(const SimTK::Transform* X, PoseColumns& columns);

}  // namespace jointkin
