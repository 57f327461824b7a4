// Signal processing of marker trajectories: filling short gaps and zero-lag
// low-pass filtering. Both work in place on a MarkerTrial (metres; a missing
// sample is NaN), never print, are deterministic and take O(frames) time per
// marker.
//
// A sample (one marker at one frame) is missing when any of its three
// coordinates is not finite. A gap is a maximal run of missing frames of one
// marker; a run is a maximal run of valid frames. Frames are assumed to be
// equally spaced (time_s is not consulted).
#pragma once

#include <string>
#include <vector>

#include "jointkin/marker_trial.h"

namespace jointkin {

// ---------------------------------------------------------------------------
// Gap filling

/// Valid samples taken on each side of a gap as knots of its spline.
///
/// Choice: a *local* natural cubic spline per gap rather than one spline
/// through every valid sample of the marker. A spline's dependence on a far
/// knot decays by about 2 - sqrt(3) = 0.27 per knot, so the two agree closely:
/// for a 10-frame gap in a 0.5 to 3 Hz trajectory at 100 Hz they differ by
/// 2e-9 m, 1e-5 of the interpolation error itself (0.2 mm). In exchange (1) a
/// fill never depends on data across a gap that stays unfilled (often a
/// marker swap or another part of the recording), (2) the cost is O(frames)
/// without a system over the whole trial, and (3) a fill can be checked by
/// hand from at most 20 numbers.
constexpr int kGapSplineKnotsPerSide = 10;

/// What fillGaps() did to one marker.
struct MarkerGapFill {
    std::string label;
    long gapsFilled = 0;    ///< interior gaps of at most maxGapFrames, now filled
    long framesFilled = 0;  ///< frames in those gaps
    /// Gaps still missing: interior gaps longer than maxGapFrames and gaps
    /// touching the first or last frame (a marker never seen is one gap).
    long gapsLeft = 0;
    long framesLeft = 0;  ///< frames in those gaps
};

/// What fillGaps() did to a trial.
struct GapFillReport {
    long maxGapFrames = 0;
    std::vector<MarkerGapFill> markers;  ///< one per marker, in trial order
    /// Sum over the markers (label "all").
    MarkerGapFill calcTotal() const;
};

/// Fills every interior gap of at most `maxGapFrames` frames with a natural
/// cubic spline (knots at frame indices) through up to
/// kGapSplineKnotsPerSide valid samples on each side of the gap. Knots are
/// collected outward from the gap, skipping other fillable gaps, and stop at
/// a gap that stays missing or at the ends of the trial; with one knot a side
/// the spline is the straight line between them. Each coordinate is
/// interpolated on its own; a sample is filled in all three coordinates.
/// Fills use only the samples valid on input, so the result does not depend
/// on the order of the gaps.
///
/// Gaps longer than `maxGapFrames` and gaps at either end stay missing, and
/// their samples are set to NaN in all three coordinates (a sample with one
/// NaN coordinate becomes NaN, NaN, NaN). maxGapFrames = 0 fills nothing.
/// Throws Error when maxGapFrames < 0.
GapFillReport fillGaps(MarkerTrial& trial, long maxGapFrames);

// ---------------------------------------------------------------------------
// Zero-lag Butterworth low-pass

/// One second-order section of a digital filter, a0 = 1:
/// H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
/// A first-order section has b2 = a2 = 0.
struct SecondOrderSection {
    double b0 = 1, b1 = 0, b2 = 0;
    double a1 = 0, a2 = 0;
};

/// The digital Butterworth low-pass of `order` (1..8) with its -3 dB point at
/// `cutoff_hz`, for samples at `rate_hz`: the analog prototype mapped by the
/// bilinear transform with the cutoff pre-warped, so that
/// |H(f)|^2 = 1 / (1 + (tan(pi f / rate) / tan(pi cutoff / rate))^(2 order)).
/// Returned as order/2 second-order sections and, for an odd order, a
/// first-order section last; each section has unit gain at 0 Hz.
/// Throws Error unless 0 < cutoff_hz < rate_hz / 2 and 1 <= order <= 8.
std::vector<SecondOrderSection> calcButterworthSections(double cutoff_hz, int order,
                                                        double rate_hz);

/// Samples added at each end of a run before filtering: 3 (order + 1), the
/// default padlen of scipy.signal.filtfilt and sosfiltfilt for a Butterworth
/// of that order.
int findLowpassPadFrames(int order);
/// Runs shorter than this (3 order + 1 samples) are left unfiltered: MATLAB's
/// filtfilt refuses data of 3 order samples or fewer.
int findMinLowpassRunFrames(int order);

/// What applyLowpass() did to one marker.
struct MarkerLowpass {
    std::string label;
    long runsFiltered = 0;  ///< runs filtered, with full or reduced padding
    /// Runs of findMinLowpassRunFrames() to findLowpassPadFrames() samples:
    /// filtered with the padding reduced to run length - 1.
    long runsReducedPadding = 0;
    long runsUnfiltered = 0;    ///< runs shorter than findMinLowpassRunFrames(), left as they were
    long framesUnfiltered = 0;  ///< valid frames in those runs
};

/// What applyLowpass() did to a trial.
struct LowpassReport {
    int padFrames = 0;                   ///< findLowpassPadFrames(order)
    int minRunFrames = 0;                ///< findMinLowpassRunFrames(order)
    std::vector<MarkerLowpass> markers;  ///< one per marker, in trial order
    /// Sum over the markers (label "all").
    MarkerLowpass calcTotal() const;
};

/// Zero-lag low-pass of every marker coordinate: the Butterworth of
/// calcButterworthSections() run forward and then backward (filtfilt), so the
/// phase is zero and the magnitude response is |H(f)|^2.
///
/// `cutoff_hz` is the cutoff of a *single* pass, as in MATLAB's butter +
/// filtfilt and scipy.signal.butter + filtfilt: the combined filter is
/// -6 dB at cutoff_hz, and its -3 dB point is lower, at
/// rate/pi * atan(tan(pi cutoff/rate) * (sqrt(2) - 1)^(1/(2 order))).
///
/// Each run of valid samples is filtered on its own, so a gap never smears
/// into its neighbours; missing samples are left as they are. A run is
/// extended at both ends by odd reflection about its end sample
/// (2 x[0] - x[k]) by findLowpassPadFrames(order) samples, or by run length
/// - 1 when the run is not longer than that, and each pass starts in the steady
/// state of the first sample it sees (scipy's sosfiltfilt with padtype
/// "odd": the output equals scipy's to rounding). Runs shorter than
/// findMinLowpassRunFrames(order) are left unfiltered and reported.
///
/// Throws Error unless rate_hz > 0, 0 < cutoff_hz < rate_hz / 2 and
/// 1 <= order <= 8 (the trial is then unchanged).
LowpassReport applyLowpass(MarkerTrial& trial, double cutoff_hz, int order, double rate_hz);

}  // namespace jointkin
