// The cluster-fit technical-frame rule: a cluster of three or more markers
// fitted to its static shape by a least-squares rigid fit (Soderkvist & Wedin
// 1993) in every frame, and the fit itself. Metres, lab frame (Gcs).
// Notation: docs/notation.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "jointkin/frames.h"
#include "jointkin/rules.h"

namespace jointkin {

/// The rigid pose X_GcsLcs that minimises sum_i |X_GcsLcs * p_Lcs.col(i) -
/// p_Gcs.col(i)|^2 over n >= 3 point pairs (columns), with det R = +1.
/// `rms_m` is the RMS of the remaining distances. FrameDegenerate (NaN pose
/// and rms) when the points do not fix a rotation: sigma2 < sigma1 *
/// sin^2(minAngle), sigma the singular values of the cross-covariance, i.e.
/// for noise-free data the points' spread across their main line is less than
/// sin(minAngle) of their spread along it.
FrameFlag calcLeastSquaresPose(const Eigen::Ref<const Eigen::Matrix3Xd>& p_Lcs,
                               const Eigen::Ref<const Eigen::Matrix3Xd>& p_Gcs, double minAngle_rad,
                               SimTK::Transform& X_GcsLcs, double& rms_m);

/// A cluster of three or more markers fitted by least squares in every frame.
/// The Lcs is the three-marker frame (ThreeMarkerFrame rule) of markers
/// `origin`, `axis`, `plane` in the static trial; the cluster's reference
/// shape is every marker's static position in that Lcs. Each dynamic frame
/// fits the shape to whichever markers are present: fewer than `minMarkers`
/// gives FrameMissingMarker. On noise-free data the fit reproduces the
/// three-marker rule. Until calibrate() is called, calcPoses() is the
/// three-marker rule on origin, axis and plane.
class ClusterFitFrameRule final : public TechnicalFrameRule {
  public:
    /// `origin`, `axis` and `plane` must be three different names of `markers`
    /// (asserted; the model reader checks it for users).
    ClusterFitFrameRule(std::vector<std::string> markers, const std::string& origin,
                        const std::string& axis, const std::string& plane, int minMarkers,
                        double minAngle_rad);
    const char* typeName() const override { return "ClusterFitFrame"; }
    const std::vector<std::string>& markerNames() const override { return markers_; }
    void calcPoses(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                   unsigned char* flags) const override;
    void calcPosesWithResidual(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                               unsigned char* flags, double* fitResidual_m) const override;
    /// The calibrated copy: the reference shape from the static trial. Throws
    /// Error naming the static file and marker if a cluster marker is NaN, or
    /// if origin, axis and plane are collinear there.
    std::shared_ptr<const TechnicalFrameRule> calibrate(
        const MarkerTrial& staticTrial) const override;

    bool isCalibrated() const { return calibrated_; }
    /// p_LcsM of every marker (column k = markerNames()[k]), metres; NaN
    /// before calibration.
    const Eigen::Matrix3Xd& getReferenceShape() const { return p_LcsM_; }
    /// Indices into markerNames() of origin, axis, plane.
    const std::array<int, 3>& getReferenceMarkers() const { return reference_; }
    int getMinMarkers() const { return minMarkers_; }
    double getMinAngle() const { return minAngle_rad_; }

  private:
    std::vector<std::string> markers_;
    std::array<int, 3> reference_;
    int minMarkers_;
    double minAngle_rad_;
    bool calibrated_ = false;
    Eigen::Matrix3Xd p_LcsM_;
};

}  // namespace jointkin
