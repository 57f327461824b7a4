// C3D files (c3d.org), the binary format of Vicon, Qualisys, Motion Analysis
// and most other motion-capture systems. Written from the format description
// in "The C3D File Format User Guide" (Motion Lab Systems, C3D.org).
//
// Supported: Intel, DEC (VAX F-float) and SGI/MIPS (big-endian) files, integer
// and floating-point point storage, interleaved analog samples, the header
// event section and the EVENT group. Every offset is checked against the file:
// a truncated or inconsistent file throws jointkin::Error naming the file and
// the header word, parameter or data block that is wrong, never reads outside
// the file.
//
// Missing samples: a point sample is missing (NaN in all three coordinates)
// when its residual word is negative (the C3D rule), when a coordinate is not
// finite, or when all three coordinates are exactly 0 (the convention of
// writers that zero out gaps). A real marker exactly at the lab origin is
// therefore read as missing.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace jointkin {

/// Number format of a C3D file, from the processor byte of the parameter
/// section (84 Intel, 85 DEC, 86 MIPS).
enum class C3dProcessor { Intel, Dec, Mips };
/// "Intel", "DEC", "MIPS".
const char* toString(C3dProcessor processor);

/// One parameter of the parameter section, decoded to host numbers.
struct C3dParameter {
    std::string group;  ///< group name as stored ("POINT"); empty if the group is undefined
    std::string name;   ///< parameter name as stored ("LABELS")
    std::string description;
    int type = 0;                ///< -1 char, 1 byte, 2 int16, 4 float
    std::vector<int> dims;       ///< empty for a scalar
    bool locked = false;         ///< negative name length in the file
    std::size_t dataOffset = 0;  ///< byte offset of the data in the file (for diagnostics)
    /// Numeric data (types 1, 2, 4), first dimension fastest. Bytes are unsigned.
    std::vector<double> numbers;
    /// Char data: one string per column of the first dimension, trailing
    /// spaces and NULs removed. A 1-D char parameter is one string.
    std::vector<std::string> strings;
};

/// A point event ("RHS" at 5.4 s) from the header event section or the EVENT group.
struct C3dEvent {
    std::string label;
    std::string context;  ///< EVENT:CONTEXTS ("Left", "Right", ...); empty from the header
    double time_s = 0;    ///< seconds from the start of the recording
    bool fromHeader = false;
};

/// The content of a C3D file in the file's own units (POINT:UNITS).
struct C3dFile {
    std::string sourceFile;
    C3dProcessor processor = C3dProcessor::Intel;
    bool isFloat = true;  ///< float storage (POINT:SCALE < 0) or scaled int16
    double scale = -1;    ///< POINT:SCALE as stored; its magnitude is the int16 resolution
    double rate_hz = 0;   ///< POINT:RATE
    int firstFrame = 1;   ///< 1-based number of the first stored frame (header word 4)
    int lastFrame = 0;    ///< number of the last stored frame
    std::string units;    ///< POINT:UNITS, trimmed ("mm"); empty if absent
    /// POINT:LABELS, then LABELS2, LABELS3 ... (POINT:USED of them), trimmed,
    /// with a "Subject:" prefix removed.
    std::vector<std::string> labels;
    /// The removed prefix of each label ("" when it had none).
    std::vector<std::string> labelSubjects;
    /// The first non-empty entry of labelSubjects: the subject of the trial.
    std::string subject;
    std::vector<std::string> descriptions;  ///< POINT:DESCRIPTIONS, "" where absent
    /// What each point holds: "" for a marker (a position in `units`), else
    /// the POINT parameter listing its label: "ANGLES", "FORCES", "MOMENTS",
    /// "POWERS", "SCALARS", "REACTIONS" or a group POINT:TYPE_GROUPS names.
    /// Vicon and other systems store their model outputs as such points.
    std::vector<std::string> pointTypes;
    /// Unit of each point: `units` for a marker, else its type's unit
    /// parameter (POINT:ANGLE_UNITS for ANGLES, or the one TYPE_GROUPS
    /// names); "" when the file has none.
    std::vector<std::string> pointUnits;
    /// points[m].col(f) = marker m at frame f, in `units`; NaN when missing.
    std::vector<Eigen::Matrix3Xd> points;
    /// residuals[m](f) in `units`; -1 where the sample is missing.
    std::vector<Eigen::RowVectorXd> residuals;
    double analogRate_hz = 0;  ///< ANALOG:RATE; 0 when there is no analog data
    std::vector<std::string> analogLabels;
    std::vector<std::string> analogUnits;  ///< ANALOG:UNITS per channel, "" where absent
    /// Raw stored analog values (no ANALOG:SCALE/OFFSET applied):
    /// analog(channel, f * samplesPerFrame + s).
    Eigen::MatrixXd analog;
    /// The EVENT group when it holds events, else the header event section.
    std::vector<C3dEvent> events;
    std::vector<C3dParameter> parameters;  ///< every parameter, in file order

    long frameCount() const { return long{lastFrame} - firstFrame + 1; }
    int pointCount() const { return static_cast<int>(labels.size()); }
    /// Analog samples per point frame (ANALOG:RATE / POINT:RATE); 0 without analog.
    int analogSamplesPerFrame() const;
    /// First parameter GROUP:NAME (case-insensitive), or nullptr.
    const C3dParameter* findParameter(const std::string& group, const std::string& name) const;
};

/// Channels of a C3D file that are not markers, for a person (jointkin
/// inspect): the points of one type (C3dFile::pointTypes), or the analog
/// channels (name "ANALOG").
struct C3dChannelGroup {
    std::string name;  ///< "ANGLES", "FORCES", ..., "ANALOG"
    double rate_hz = 0;
    std::vector<std::string> labels;
    std::vector<std::string> units;    ///< per channel, "" when the file gives none
    std::vector<long> missingSamples;  ///< per channel: missing point frames (0 for analog)
};

/// The non-marker points grouped by type in the order the types first occur,
/// then the analog channels (when there are any).
std::vector<C3dChannelGroup> listC3dNonMarkerChannels(const C3dFile& file);

/// Reads a whole C3D file. Throws Error naming the file and the part that is
/// wrong for unreadable, truncated or inconsistent files.
C3dFile readC3dFile(const std::string& path);

// readC3dTrial(), the C3D file as a MarkerTrial, is in trial_io.h with the
// other trial readers; writeC3dFile() is in c3d_writer.h.

}  // namespace jointkin
