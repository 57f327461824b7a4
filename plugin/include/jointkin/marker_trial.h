// Marker trajectories of one trial, as read from a file. Metres, lab frame.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "jointkin/time_column.h"
#include "jointkin/units.h"

namespace jointkin {

/// A point of the file that is not a marker: a model output such as a C3D
/// POINT:ANGLES entry. Kept out of MarkerTrial::labels so that no model
/// reads it as a position; its name is kept so that an error can say why.
struct NonMarkerPoint {
    std::string label;
    std::string type;  ///< what it holds, as the file lists it: "ANGLES", "FORCES", ...
};

/// One trial of marker trajectories in the lab frame (Gcs), in metres.
/// A missing sample is NaN in all three coordinates, never zero.
struct MarkerTrial {
    std::string sourceFile;           ///< path as given by the user
    std::vector<std::string> labels;  ///< marker names, unique
    /// positions[m].col(f) = position of marker m at frame f, metres in Gcs.
    /// Column-major, so one frame's x, y, z are contiguous.
    std::vector<Eigen::Matrix3Xd> positions;
    TimeColumn time_s;                        ///< one per frame, seconds
    LengthUnit fileUnit = LengthUnit::Metre;  ///< unit the file was stored in
    std::string unitSource;  ///< how fileUnit was decided: "file header", "--units", ...
    /// Numeric parameters the file holds, by "GROUP:NAME" as stored (a C3D
    /// file's parameter section, e.g. "PROCESSING:RLegLength"), in the file's
    /// own units and untouched by any import step. Empty for formats without
    /// parameters.
    std::map<std::string, std::vector<double>> parameters;
    std::vector<NonMarkerPoint> nonMarkerPoints;  ///< left out of labels (C3D model outputs)
    /// Frames per second as the reader decided it (resolveTrialRate, trial_io.h):
    /// the file's declared rate, checked against time_s, or the time column's.
    /// NaN when the reader did not set it.
    double rate_hz = std::numeric_limits<double>::quiet_NaN();
    std::string rateSource;  ///< where rate_hz came from: "DataRate", "time column", ...
    /// One unit of the last printed decimal of the time column (0 for binary
    /// times), as the reader gave it to resolveTrialRate.
    double timeResolution_s = 0;

    long frameCount() const { return static_cast<long>(time_s.size()); }
    int markerCount() const { return static_cast<int>(labels.size()); }
    /// Frames per second, Hz: rate_hz when the reader set it, otherwise
    /// findTimeStepRate().
    double findSampleRate() const;
    /// 1 / the median of the time steps, Hz, so a few dropped frames do not
    /// move it. NaN with fewer than 2 frames or a median step that is not
    /// positive. Cost: one pass over time_s for regularly sampled times;
    /// a copy of the steps and a partial sort for jittered ones.
    double findTimeStepRate() const;
    /// Index of `label` in labels, or -1.
    int findMarker(const std::string& label) const;
    /// Values of parameter "GROUP:NAME" (compared ignoring case, as C3D
    /// names are), or nullptr when the trial has none of that name.
    const std::vector<double>* findParameter(const std::string& name) const;
    /// Appends a marker (positions in metres) after checking the name is new
    /// and the frame count matches. Throws Error naming sourceFile otherwise.
    void addMarker(const std::string& label, Eigen::Matrix3Xd positions_m);
};

/// Reduces a multi-frame static trial to one frame: the NaN-aware mean of
/// each marker coordinate (frames where the marker is missing are ignored;
/// a marker missing in every frame stays NaN). Time becomes the mean time.
MarkerTrial calcStaticMean(const MarkerTrial& trial);

}  // namespace jointkin
