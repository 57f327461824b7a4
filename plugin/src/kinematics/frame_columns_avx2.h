// The AVX2 part of the column kernel (frame_columns.h), private to the
// library. Includes nothing, so that no inline function of another header is
// compiled with -mavx2 into frame_columns_avx2.cpp.
#pragma once

namespace jointkin {

/// The columns of one tile of the three-marker rule: origin, axis and plane
/// markers in, as columns (o, a, p: x, y, z each) or, where rows[0] is set,
/// as rows (rows[k][3 * f + c], k = origin, axis, plane); X_GcsLcs (rotation
/// and origin) and `built` (1 where the frame could be built, else 0) out.
struct TriadPointers {
    const double *o[3], *a[3], *p[3];
    const double* rows[3] = {nullptr, nullptr, nullptr};
    double *R[3][3], *t[3], *built;
};

/// The construction of calcThreeMarkerFrameSine() (frames.h) on frames
/// [0, n - n % 4), four at a time. Call only where hasAvx2(). Returns the
/// frames done; the caller does the rest and the frames not built.
long buildThreeMarkerFramesAvx2(const TriadPointers& c, double minEdge_m, double sinMinAngle,
                                long n);

/// The atan2 arguments of calcCardanArguments() (euler false) or
/// calcEulerArguments() (sequence_arguments.h) for axes i, j, k on frames
/// [0, n - n % 4), four at a time: R[3 * r + c] is the column of element
/// (r, c) of the rotations, y[m * stride + f] and x[m * stride + f] the pair
/// of angle m. Call only where hasAvx2(). Returns the frames done.
long calcSequenceArgumentsAvx2(const double* const* R, int i, int j, int k, bool euler, long n,
                               long stride, double* y, double* x);

}  // namespace jointkin
