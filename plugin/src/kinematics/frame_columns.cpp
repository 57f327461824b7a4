// The per-frame kernel column by column (frame_columns.h). Each loop runs
// over the frames of a tile with no dependence between frames, and is built
// twice: for AVX2 and for the baseline processor, the better one chosen when
// the library loads. Neither build may contract a * b + c into a fused
// multiply-add (AVX2 does not include FMA, and GCC fuses only where the
// target has it), so both round exactly as the per-frame expressions do.
// Notation: docs/notation.md.
#include "kinematics/frame_columns.h"

#include <cmath>

#include "jointkin/frames.h"
#include "kinematics/sequence_arguments.h"
#include "support/bulk_math.h"
#include "support/numbers.h"

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define JOINTKIN_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define JOINTKIN_VECTOR_CLONES
#endif

namespace jointkin {
namespace {

// A frame f of a tile of rotation columns, read as a matrix by
// sequence_arguments.h.
struct ColumnFrame {
    const PoseColumns& R;
    long f;
    double operator()(int i, int j) const { return R.R(i, j)[f]; }
};

}  // namespace

namespace {

// calcThreeMarkerPoseColumns() with the markers as columns of `triad` or,
// where `rows` is given, as rows (the AVX2 loop reads them directly).
void calcThreeMarkerPoses(const double* const* rows, TriadColumns& triad, double sinMinAngle,
                          PoseColumns& X_GcsLcs, unsigned char* flags) {
    const long n = triad.n;
    X_GcsLcs.resize(n);
    TriadPointers c;
    for (int k = 0; k < 3; ++k) {
        c.o[k] = triad.column(0, k);
        c.a[k] = triad.column(1, k);
        c.p[k] = triad.column(2, k);
        if (rows) c.rows[k] = rows[k];
        for (int j = 0; j < 3; ++j) c.R[k][j] = X_GcsLcs.R(k, j);
        c.t[k] = X_GcsLcs.p(k);
    }
    c.built = triad.built.data();
    auto marker = [&](int k, int i, long f) {
        return rows ? rows[k][3 * f + i] : triad.column(k, i)[f];
    };
    // Four frames at a time where the processor has AVX2, the rest one by one.
    const long vectorised =
        hasAvx2() ? buildThreeMarkerFramesAvx2(c, kMinEdge_m, sinMinAngle, n) : 0;
    // The others through the scalar rule itself, whose operations the AVX2
    // loop repeats (frames.cpp).
    for (long f = vectorised; f < n; ++f) {
        const SimTK::Vec3 origin(marker(0, 0, f), marker(0, 1, f), marker(0, 2, f)),
            axis(marker(1, 0, f), marker(1, 1, f), marker(1, 2, f)),
            plane(marker(2, 0, f), marker(2, 1, f), marker(2, 2, f));
        SimTK::Transform X;
        c.built[f] = calcThreeMarkerFrameSine(origin, axis, plane, sinMinAngle, X) == FrameOk;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) X_GcsLcs.R(i, j)[f] = X.R().asMat33()(i, j);
            X_GcsLcs.p(i)[f] = X.p()[i];
        }
    }
    // The few frames that cannot be built: a NaN pose, and why.
    for (long f = 0; f < n; ++f) {
        flags[f] = FrameOk;
        if (c.built[f] != 0) continue;
        for (int k = 0; k < PoseColumns::kColumns; ++k) X_GcsLcs.column(k)[f] = kNaN;
        bool finite = true;
        for (int k = 0; k < 9; ++k) finite = finite && std::isfinite(marker(k / 3, k % 3, f));
        flags[f] = finite ? FrameDegenerate : FrameMissingMarker;
    }
}

}  // namespace

void calcThreeMarkerPoseColumns(TriadColumns& triad, double sinMinAngle, PoseColumns& X_GcsLcs,
                                unsigned char* flags) {
    calcThreeMarkerPoses(nullptr, triad, sinMinAngle, X_GcsLcs, flags);
}

void calcThreeMarkerPoseRows(const double* const rows[3], long n, double sinMinAngle,
                             TriadColumns& triad, PoseColumns& X_GcsLcs, unsigned char* flags) {
    triad.resize(n);
    calcThreeMarkerPoses(rows, triad, sinMinAngle, X_GcsLcs, flags);
}

JOINTKIN_VECTOR_CLONES
void composePoseColumns(const PoseColumns& X_GcsLcs, const SimTK::Transform& X_LcsAcs,
                        PoseColumns& X_GcsAcs) {
    const long n = X_GcsLcs.n;
    X_GcsAcs.resize(n);
    const SimTK::Mat33& C = X_LcsAcs.R();
    const SimTK::Vec3& c = X_LcsAcs.p();
    for (int i = 0; i < 3; ++i) {
        const double *L0 = X_GcsLcs.R(i, 0), *L1 = X_GcsLcs.R(i, 1), *L2 = X_GcsLcs.R(i, 2);
        for (int j = 0; j < 3; ++j) {
            double* A = X_GcsAcs.R(i, j);
            const double C0 = C(0, j), C1 = C(1, j), C2 = C(2, j);
            for (long f = 0; f < n; ++f) A[f] = L0[f] * C0 + L1[f] * C1 + L2[f] * C2;
        }
        const double* pL = X_GcsLcs.p(i);
        double* pA = X_GcsAcs.p(i);
        for (long f = 0; f < n; ++f) pA[f] = pL[f] + (L0[f] * c[0] + L1[f] * c[1] + L2[f] * c[2]);
    }
}

JOINTKIN_VECTOR_CLONES
void calcPointRows(const PoseColumns& X_GcsLcs, const SimTK::Vec3& p_LcsL, double* p_GcsL) {
    const long n = X_GcsLcs.n;
    for (int i = 0; i < 3; ++i) {
        const double *L0 = X_GcsLcs.R(i, 0), *L1 = X_GcsLcs.R(i, 1), *L2 = X_GcsLcs.R(i, 2);
        const double* pL = X_GcsLcs.p(i);
        for (long f = 0; f < n; ++f)
            p_GcsL[3 * f + i] = pL[f] + (L0[f] * p_LcsL[0] + L1[f] * p_LcsL[1] + L2[f] * p_LcsL[2]);
    }
}

JOINTKIN_VECTOR_CLONES
void calcRelativeRotationColumns(const PoseColumns& X_GcsProx, const PoseColumns& X_GcsDist,
                                 PoseColumns& R_ProxDist) {
    const long n = X_GcsProx.n;
    R_ProxDist.resize(n);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const double *P0 = X_GcsProx.R(0, i), *P1 = X_GcsProx.R(1, i), *P2 = X_GcsProx.R(2, i);
            const double *D0 = X_GcsDist.R(0, j), *D1 = X_GcsDist.R(1, j), *D2 = X_GcsDist.R(2, j);
            double* out = R_ProxDist.R(i, j);
            for (long f = 0; f < n; ++f) out[f] = P0[f] * D0[f] + P1[f] * D1[f] + P2[f] * D2[f];
        }
}

JOINTKIN_VECTOR_CLONES
void calcRelativeRotationFromTechnicalColumns(const PoseColumns& X_GcsLcsProx,
                                              const SimTK::Rotation& R_LcsAcsProx,
                                              const PoseColumns& X_GcsLcsDist,
                                              const SimTK::Rotation& R_LcsAcsDist,
                                              PoseColumns& R_ProxDist) {
    const long n = X_GcsLcsProx.n;
    R_ProxDist.resize(n);
    double cp[3][3], cd[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            cp[r][c] = R_LcsAcsProx.asMat33()(r, c);
            cd[r][c] = R_LcsAcsDist.asMat33()(r, c);
        }
    const double *lp[3][3], *ld[3][3];
    double* out[3][3];
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            lp[i][j] = X_GcsLcsProx.R(i, j);
            ld[i][j] = X_GcsLcsDist.R(i, j);
            out[i][j] = R_ProxDist.R(i, j);
        }
    }
    // The outputs are columns of their own: no frame's store reaches another
    // frame's inputs.
#pragma GCC ivdep
    for (long f = 0; f < n; ++f) {
        // composePoseColumns() and calcRelativeRotationColumns(), the same
        // products and sums in the same order, held in registers.
        double ap[3][3], ad[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                ap[i][j] = lp[i][0][f] * cp[0][j] + lp[i][1][f] * cp[1][j] + lp[i][2][f] * cp[2][j];
                ad[i][j] = ld[i][0][f] * cd[0][j] + ld[i][1][f] * cd[1][j] + ld[i][2][f] * cd[2][j];
            }
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                out[i][j][f] = ap[0][i] * ad[0][j] + ap[1][i] * ad[1][j] + ap[2][i] * ad[2][j];
    }
}

JOINTKIN_VECTOR_CLONES
void calcSequenceAngleColumns(const PoseColumns& R_PD, const RotationSequence& sequence, double* q,
                              std::vector<double>& scratch) {
    const long n = R_PD.n;
    const auto size = static_cast<size_t>(n);
    const BodyOrder order = makeBodyOrder(sequence);
    // y, x and the angles, three columns each, calcColumnStride(n) apart.
    const long stride = calcColumnStride(n);
    scratch.resize(static_cast<size_t>(9 * stride));
    double* y = scratch.data();  // y[m * stride + f]
    double* x = y + 3 * stride;
    double* angle = x + 3 * stride;
    // calcArguments(): four frames at a time where the processor has AVX2, the
    // rest one by one.
    const double* columns[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) columns[3 * r + c] = R_PD.R(r, c);
    const bool euler = order.a1 == order.a3;
    const int i = order.a1, j = order.a2, k = euler ? 3 - i - j : order.a3;
    const long vectorised =
        hasAvx2() ? calcSequenceArgumentsAvx2(columns, i, j, k, euler, n, stride, y, x) : 0;
    for (long f = vectorised; f < n; ++f) {
        const ColumnFrame R{R_PD, f};
        const AngleArguments a =
            euler ? calcEulerArguments(R, i, j, k) : calcCardanArguments(R, i, j, k);
        for (int m = 0; m < 3; ++m) {
            y[m * stride + f] = a.y[m];
            x[m * stride + f] = a.x[m];
        }
    }
    for (int m = 0; m < 3; ++m) {
        calcAtan2(y + m * stride, x + m * stride, angle + m * stride, size);
        const double* from = angle + m * stride;
        double* to = q + (order.reversed ? 2 - m : m);
        for (long f = 0; f < n; ++f) to[3 * f] = from[f];
    }
}

void storePoseColumns(const PoseColumns& columns, SimTK::Transform* X) {
    for (long f = 0; f < columns.n; ++f) {
        SimTK::Mat33& R = X[f].updR();
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) R(i, j) = columns.R(i, j)[f];
        for (int i = 0; i < 3; ++i) X[f].updP()[i] = columns.p(i)[f];
    }
}

void loadPoseColumns(const SimTK::Transform* X, PoseColumns& columns) {
    for (long f = 0; f < columns.n; ++f) {
        const SimTK::Mat33& R = X[f].R();
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) columns.R(i, j)[f] = R(i, j);
        for (int i = 0; i < 3; ++i) columns.p(i)[f] = X[f].p()[i];
    }
}

}  // namespace jointkin
