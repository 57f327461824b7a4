// Least-squares rigid fit of a marker cluster after Soderkvist I. & Wedin P.-A.
// (1993), "Determining the movements of the skeleton using well-configured
// markers", J Biomech 26(12):1473-1477: with centroids a_bar (reference) and
// b_bar (measured) and the cross-covariance C = sum_i (b_i - b_bar)(a_i -
// a_bar)^T = U S V^T, the rotation is R = U diag(1, 1, det(U V^T)) V^T (the
// last factor rules out a reflection) and the translation t = b_bar - R a_bar.
// Notation: docs/notation.md.
#include "jointkin/cluster_fit_frame.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cassert>
#include <cmath>

#include "jointkin/error.h"
#include "jointkin/marker_trial.h"
#include "support/numbers.h"

namespace jointkin {
namespace {
/// Smallest useful scatter of a cluster: 1e-9 m markers, squared.
constexpr double kMinScatter_m2 = 1e-18;

int findIndex(const std::vector<std::string>& names, const std::string& name) {
    for (size_t k = 0; k < names.size(); ++k)
        if (names[k] == name) return static_cast<int>(k);
    return -1;
}

// The one place where an Eigen rotation becomes a Simbody one.
SimTK::Transform makeTransform(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
    const SimTK::Mat33 m(R(0, 0), R(0, 1), R(0, 2),  //
                         R(1, 0), R(1, 1), R(1, 2),  //
                         R(2, 0), R(2, 1), R(2, 2));
    return SimTK::Transform(SimTK::Rotation(m, true), SimTK::Vec3(p[0], p[1], p[2]));
}

}  // namespace

FrameFlag calcLeastSquaresPose(const Eigen::Ref<const Eigen::Matrix3Xd>& p_Lcs,
                               const Eigen::Ref<const Eigen::Matrix3Xd>& p_Gcs, double minAngle_rad,
                               SimTK::Transform& X_GcsLcs, double& rms_m) {
    assert(p_Lcs.cols() == p_Gcs.cols());
    const Eigen::Index n = p_Lcs.cols();
    if (n < 3) {
        X_GcsLcs = makeNaNTransform();
        rms_m = kNaN;
        return FrameMissingMarker;
    }
    const Eigen::Vector3d a_bar = p_Lcs.rowwise().mean();
    const Eigen::Vector3d b_bar = p_Gcs.rowwise().mean();
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (Eigen::Index i = 0; i < n; ++i)
        C.noalias() += (p_Gcs.col(i) - b_bar) * (p_Lcs.col(i) - a_bar).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d& sigma = svd.singularValues();  // descending
    const double sinMin = std::sin(minAngle_rad);
    // Written so that NaN input fails the test too.
    if (!(sigma[0] >= kMinScatter_m2 && sigma[1] >= sigma[0] * sinMin * sinMin)) {
        X_GcsLcs = makeNaNTransform();
        rms_m = kNaN;
        return FrameDegenerate;
    }
    const Eigen::Matrix3d& U = svd.matrixU();
    const Eigen::Matrix3d& V = svd.matrixV();
    Eigen::Vector3d d(1, 1, (U * V.transpose()).determinant() < 0 ? -1 : 1);
    const Eigen::Matrix3d R = U * d.asDiagonal() * V.transpose();
    const Eigen::Vector3d t = b_bar - R * a_bar;
    double sum = 0;
    for (Eigen::Index i = 0; i < n; ++i) sum += (R * p_Lcs.col(i) + t - p_Gcs.col(i)).squaredNorm();
    rms_m = std::sqrt(sum / static_cast<double>(n));
    X_GcsLcs = makeTransform(R, t);
    return FrameOk;
}

ClusterFitFrameRule::ClusterFitFrameRule(std::vector<std::string> markers,
                                         const std::string& origin, const std::string& axis,
                                         const std::string& plane, int minMarkers,
                                         double minAngle_rad)
    : markers_(std::move(markers)),
      reference_{findIndex(markers_, origin), findIndex(markers_, axis),
                 findIndex(markers_, plane)},
      minMarkers_(minMarkers),
      minAngle_rad_(minAngle_rad),
      p_LcsM_(Eigen::Matrix3Xd::Constant(3, static_cast<Eigen::Index>(markers_.size()), kNaN)) {
    assert(reference_[0] >= 0 && reference_[1] >= 0 && reference_[2] >= 0);
    assert(minMarkers_ >= 3);
}

void ClusterFitFrameRule::calcPoses(const double* const* markers, long n,
                                    SimTK::Transform* X_GcsLcs, unsigned char* flags) const {
    calcPosesWithResidual(markers, n, X_GcsLcs, flags, nullptr);
}

void ClusterFitFrameRule::calcPosesWithResidual(const double* const* markers, long n,
                                                SimTK::Transform* X_GcsLcs, unsigned char* flags,
                                                double* fitResidual_m) const {
    if (!calibrated_) {  // the reference three-marker rule
        const double sinMin = std::sin(minAngle_rad_);
        const double* o = markers[reference_[0]];
        const double* x = markers[reference_[1]];
        const double* p = markers[reference_[2]];
        for (long f = 0; f < n; ++f) {
            const long i = 3 * f;
            flags[f] = calcThreeMarkerFrameSine(
                SimTK::Vec3(o[i], o[i + 1], o[i + 2]), SimTK::Vec3(x[i], x[i + 1], x[i + 2]),
                SimTK::Vec3(p[i], p[i + 1], p[i + 2]), sinMin, X_GcsLcs[f]);
            if (fitResidual_m) fitResidual_m[f] = kNaN;
        }
        return;
    }
    const Eigen::Index m = static_cast<Eigen::Index>(markers_.size());
    Eigen::Matrix3Xd a(3, m), b(3, m);  // present markers: reference and measured
    for (long f = 0; f < n; ++f) {
        Eigen::Index k = 0;
        for (Eigen::Index i = 0; i < m; ++i) {
            const double* q = markers[i] + 3 * f;
            if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]))) continue;
            a.col(k) = p_LcsM_.col(i);
            b.col(k) << q[0], q[1], q[2];
            ++k;
        }
        double rms = kNaN;
        if (k < minMarkers_) {
            X_GcsLcs[f] = makeNaNTransform();
            flags[f] = FrameMissingMarker;
        } else {
            flags[f] =
                calcLeastSquaresPose(a.leftCols(k), b.leftCols(k), minAngle_rad_, X_GcsLcs[f], rms);
        }
        if (fitResidual_m) fitResidual_m[f] = rms;
    }
}

std::shared_ptr<const TechnicalFrameRule> ClusterFitFrameRule::calibrate(
    const MarkerTrial& staticTrial) const {
    const Eigen::Index m = static_cast<Eigen::Index>(markers_.size());
    Eigen::Matrix3Xd p_GcsM(3, m);
    for (Eigen::Index k = 0; k < m; ++k) {
        const std::string& name = markers_[k];
        const int index = staticTrial.findMarker(name);
        if (index < 0 || staticTrial.frameCount() < 1)
            throw Error(ErrorContext{staticTrial.sourceFile, 0, name, -1},
                        "the static trial lacks this cluster marker of a ClusterFitFrame");
        p_GcsM.col(k) = staticTrial.positions[index].col(0);
        if (!p_GcsM.col(k).allFinite())
            throw Error(ErrorContext{staticTrial.sourceFile, 0, name, 0},
                        "cluster marker is missing (NaN) in the static trial, so the cluster's "
                        "reference shape is unknown");
    }
    auto point = [&](int k) { return SimTK::Vec3(p_GcsM(0, k), p_GcsM(1, k), p_GcsM(2, k)); };
    SimTK::Transform X_GcsLcs;
    if (calcThreeMarkerFrame(point(reference_[0]), point(reference_[1]), point(reference_[2]),
                             minAngle_rad_, X_GcsLcs) != FrameOk)
        throw Error(ErrorContext{staticTrial.sourceFile, 0, markers_[reference_[0]], 0},
                    "the reference markers (origin " + markers_[reference_[0]] + ", axis " +
                        markers_[reference_[1]] + ", plane " + markers_[reference_[2]] +
                        ") coincide or are collinear in the static trial");
    auto calibrated = std::make_shared<ClusterFitFrameRule>(*this);
    const SimTK::Transform X_LcsGcs = ~X_GcsLcs;
    for (Eigen::Index k = 0; k < m; ++k) {
        const SimTK::Vec3 p_LcsM = X_LcsGcs * point(static_cast<int>(k));
        calibrated->p_LcsM_.col(k) << p_LcsM[0], p_LcsM[1], p_LcsM[2];
    }
    calibrated->calibrated_ = true;
    return calibrated;
}

}  // namespace jointkin
