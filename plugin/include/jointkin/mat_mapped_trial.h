// An uncompressed MATLAB v5 trial read in place: the file is mapped from the
// page cache and each tile of the kernel takes its markers straight from the
// file's x, y and z columns, converted on the way (docs/data-path.md). No
// buffer of the whole trial's markers is made.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "jointkin/marker_columns.h"
#include "jointkin/trial_import.h"

namespace jointkin {

/// A .mat v5 trial imported by `spec` whose markers stay in the mapped file.
/// fillColumns() gives exactly the doubles importTrial() would have stored:
/// the unit scale, the NaN rule (a sample with any NaN coordinate is NaN in
/// all three) and the lab-axes rotation computed as the reader and
/// applyLabRotation() compute them; the labels are renamed by the marker map.
class MappedMatTrial final : public MarkerColumnsSource {
  public:
    /// The trial at `path` mapped, or nullptr when the mapped path does not
    /// apply and importTrial() must read it: `spec` asks for a step over the
    /// whole trajectory (gap filling, low-pass), or the file is not an
    /// uncompressed little-endian v5 .mat whose markers are stored as
    /// doubles. Throws the Error importTrial() would throw for a bad file,
    /// unit or marker map.
    static std::unique_ptr<MappedMatTrial> open(const std::string& path, const ImportSpec& spec);
    ~MappedMatTrial() override;
    MappedMatTrial(const MappedMatTrial&) = delete;
    MappedMatTrial& operator=(const MappedMatTrial&) = delete;

    const MarkerTrial& getTrial() const override { return trial_; }
    void fillColumns(int marker, long begin, long count, double* x, double* y,
                     double* z) const override;
    /// Moves getTrial() out (time, unit, labels) for the caller to keep once
    /// the markers are read; the source must not be used after.
    MarkerTrial releaseTrial() { return std::move(trial_); }

  private:
    MappedMatTrial() = default;

    MarkerTrial trial_;    // no positions
    void* map_ = nullptr;  // the whole file
    size_t mapBytes_ = 0;
    std::vector<const double*> x_;  // per marker its x column; y and z follow it
    double scale_ = 1;              // metres per file unit
    Eigen::Matrix3d R_NewOld_;      // the lab-axes rotation
    bool identity_ = true;
};

}  // namespace jointkin
