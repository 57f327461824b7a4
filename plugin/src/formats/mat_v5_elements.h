// The top-level variables of an uncompressed MATLAB v5 file whose bytes are
// in memory (a buffer or a mapping), listed as matio's directory pass lists
// them, for the readers that take the file's bytes from there instead of
// through matio (mat_reader.cpp, mat_mapped_trial.cpp).
//
// Layout: MathWorks "MAT-File Format" (version 5), as mat_v5_check.cpp walks
// it. Run only on a file that checkMatFileLayout() has passed: this walk
// trusts the sizes the check has verified and declines what it does not read.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace jointkin {

/// One data element: its type, where its data start, their byte count, and
/// where the next element of its parent starts (after the padding).
struct MatElement {
    std::uint32_t type = 0;
    std::uint64_t dataAt = 0, bytes = 0, nextAt = 0;
};

/// A top-level array variable: what its array flags, dimensions and name say,
/// and, for a numeric or char array, the element of its real part.
struct MatV5Variable {
    std::string name;              ///< up to its first NUL, as matio keeps it
    std::uint32_t arrayClass = 0;  ///< mxDOUBLE, mxCHAR, ... (mat_v5_check.h)
    bool isComplex = false;
    bool isLogical = false;
    std::vector<std::uint64_t> dims;
    MatElement real;  ///< type 0 for a cell, struct or sparse array
};

/// Every top-level array of the little-endian v5 file `file` (`size` bytes),
/// in file order, up to where matio's listing stops (the first element that
/// is not an array, or one ending past 2 GiB). nullopt when the file is
/// big-endian, holds a compressed variable, or has an array whose
/// sub-elements this walk does not follow: matio must read such a file.
std::optional<std::vector<MatV5Variable>> listMatV5Variables(const unsigned char* file,
                                                             std::uint64_t size);

}  // namespace jointkin
