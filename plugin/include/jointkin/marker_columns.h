// Where the kernel reads a trial's markers from, a tile of frames at a time:
// a MarkerTrial in memory, or a file mapped from the page cache
// (mat_mapped_trial.h). Metres, lab frame (Gcs). See docs/data-path.md.
#pragma once

#include "jointkin/marker_trial.h"

namespace jointkin {

/// The markers of one imported trial, handed out as columns of frames.
/// Every method is const and may be called from several threads at once.
class MarkerColumnsSource {
  public:
    virtual ~MarkerColumnsSource() = default;

    /// The trial's labels (Gcs names, after the marker map), time, unit and
    /// rate. Its `positions` may be empty: the source then holds them.
    virtual const MarkerTrial& getTrial() const = 0;

    /// Frames [begin, begin + count) of marker `marker` (an index into
    /// getTrial().labels) into x, y and z, `count` values each: metres in
    /// Gcs, a missing sample NaN in all three coordinates.
    virtual void fillColumns(int marker, long begin, long count, double* x, double* y,
                             double* z) const = 0;

    /// The same frames as 3 x count rows (one frame's x, y, z side by side)
    /// when the source holds them so, else nullptr.
    virtual const double* findRows(int marker, long begin) const {
        (void)marker;
        (void)begin;
        return nullptr;
    }

    long frameCount() const { return getTrial().frameCount(); }
};

/// A MarkerTrial in memory as a MarkerColumnsSource (it must outlive this).
class MarkerTrialColumns final : public MarkerColumnsSource {
  public:
    explicit MarkerTrialColumns(const MarkerTrial& trial) : trial_(trial) {}
    const MarkerTrial& getTrial() const override { return trial_; }
    void fillColumns(int marker, long begin, long count, double* x, double* y,
                     double* z) const override;
    const double* findRows(int marker, long begin) const override;

  private:
    const MarkerTrial& trial_;
};

}  // namespace jointkin
