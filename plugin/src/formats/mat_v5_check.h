// Structural check of a MATLAB .mat file before matio reads it.
//
// matio 1.5.23 allocates what a v5 file's element headers claim (dimensions,
// name lengths, cell and struct element counts) before it reads the bytes
// behind them, so a few corrupt bytes could make it ask for gigabytes or spin
// through a 4 GB skip. checkMatFileLayout() walks the whole v5 element tree
// first and refuses any header that does not fit its parent, so that what
// matio then allocates is bounded by what the file really holds.
//
// Layout reference: MathWorks, "MAT-File Format" (version 5 MAT-files).
#pragma once

#include <cstdint>
#include <string>

namespace jointkin {

// v5 data types (MAT-File Format, table 1-1), for every reader of v5 elements.
constexpr std::uint32_t miINT8 = 1;
constexpr std::uint32_t miUINT8 = 2;
constexpr std::uint32_t miINT16 = 3;
constexpr std::uint32_t miUINT16 = 4;
constexpr std::uint32_t miINT32 = 5;
constexpr std::uint32_t miUINT32 = 6;
constexpr std::uint32_t miSINGLE = 7;
constexpr std::uint32_t miDOUBLE = 9;
constexpr std::uint32_t miINT64 = 12;
constexpr std::uint32_t miUINT64 = 13;
constexpr std::uint32_t miMATRIX = 14;
constexpr std::uint32_t miCOMPRESSED = 15;
constexpr std::uint32_t miUTF8 = 16;
constexpr std::uint32_t miUTF16 = 17;
constexpr std::uint32_t miUTF32 = 18;

// Array classes (table 1-3; matio_classes has the same numbers) and the
// flags of the array flags sub-element.
constexpr std::uint32_t mxCELL = 1;
constexpr std::uint32_t mxSTRUCT = 2;
constexpr std::uint32_t mxCHAR = 4;
constexpr std::uint32_t mxSPARSE = 5;
constexpr std::uint32_t mxDOUBLE = 6;
constexpr std::uint32_t mxUINT64 = 15;
constexpr std::uint32_t mxOPAQUE = 17;
constexpr std::uint32_t kComplexFlag = 0x0800;
constexpr std::uint32_t kLogicalFlag = 0x0200;

/// Which MAT-file format a header announces.
enum class MatFileFormat {
    V5,   ///< Level 5 (MATLAB v5 to v7, optionally zlib-compressed)
    V73,  ///< v7.3: an HDF5 file with a 512-byte MATLAB preamble
};

/// Reads the 128-byte header of the MAT file at `path` and, for a v5 file,
/// checks every data element the way matio will parse it: each sub-element
/// (array flags, dimensions, name, real and imaginary parts, sparse ir/jc,
/// struct field names and fields, cell elements) fits inside its parent;
/// dimensions are non-negative and agree with the byte count of the data;
/// compressed variables inflate to at least the size they declare. Numeric,
/// logical, char, sparse, cell and struct arrays pass; function handles,
/// objects and opaque (MCOS) variables are refused, as are more than 13
/// dimensions, nesting deeper than 32 levels and more than 10000 nested
/// arrays in one file (matio keeps each in memory, with a 40 KB copy of the
/// inflate state when compressed, and parses them all again for every
/// variable it looks up by name).
///
/// Throws Error naming the file, the variable (or the element's byte offset)
/// and what was expected. v7.3 files are left to HDF5 and to readMatTrial's
/// own size checks. Cost: an uncompressed file costs a read of each header
/// and a seek over each data block; a compressed variable costs one extra
/// inflate pass through fixed 64 KiB buffers (no decompressed data is kept),
/// data included, because matio hands back zeros without an error when a
/// compressed variable's data are cut short.
MatFileFormat checkMatFileLayout(const std::string& path);

/// checkMatFileLayout() of the file `path` whose `size` bytes are at `data`
/// (read or mapped by the caller, who has made checkInputFile()'s checks):
/// the same checks and errors, with no system call.
MatFileFormat checkMatFileLayout(const std::string& path, const unsigned char* data,
                                 std::uint64_t size);

}  // namespace jointkin
