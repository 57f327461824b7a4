// What the C3D reader and writer share, from the C3D.org format description.
// Layout:
//   block 1 (512 bytes)   header: 16-bit words, the event section at word 150
//   block P (header byte 1) parameter section: 4-byte header, then groups
//                         and parameters linked by "offset to next" words
//   block DATA_START      frames: 4 values per point (x, y, z, residual
//                         word), then ANALOG:USED x samples-per-frame values
// Numbers are little-endian (Intel, DEC) or big-endian (MIPS); floats are
// IEEE except on DEC, which stores VAX F-floats.
#pragma once

#include <cstddef>
#include <string>

#include "jointkin/error.h"

namespace jointkin::c3d {

inline constexpr std::size_t kBlockBytes = 512;
inline constexpr unsigned kC3dKey = 0x50;           // second byte of the file
inline constexpr unsigned kProcessorBase = 83;      // processor byte = 83 + 1/2/3
inline constexpr unsigned kHeaderEventKey = 12345;  // header word 150: 4-char event labels
inline constexpr int kMaxHeaderEvents = 18;
inline constexpr std::size_t kHeaderEventKeyByte = 298;
inline constexpr std::size_t kHeaderEventCountByte = 300;
inline constexpr std::size_t kHeaderEventTimesByte = 304;
inline constexpr std::size_t kHeaderEventFlagsByte = 376;
inline constexpr std::size_t kHeaderEventLabelsByte = 396;
inline constexpr int kMaxLabelsPerParameter = 255;  // a dimension is one byte

[[noreturn]] inline void throwC3dError(const std::string& path, const std::string& item,
                                       const std::string& what) {
    throw Error(ErrorContext{path, 0, item, -1}, what);
}

}  // namespace jointkin::c3d
