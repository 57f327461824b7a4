// Shared pieces of the libFuzzer targets: handing an input to a reader that
// takes a path, and the invariants every successfully read trial must keep.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "jointkin/c3d_reader.h"
#include "jointkin/marker_trial.h"

namespace jointkin::fuzz {

/// Writes the input to one in-memory file (memfd_create, created once and
/// truncated on every call) and returns a path to it, /proc/self/fd/N. Each
/// open of that path starts at offset 0, like a regular file.
std::string writeInputFile(const std::uint8_t* data, std::size_t size);

/// What checkTrial() demands of the NaN convention.
enum class NanRule {
    AllThree,  ///< a sample is finite in x, y, z or NaN in all three (SPEC)
    Any,       ///< not checked (for a reader known to break it; see the target)
};

/// Aborts (a fuzzer "crash") when a trial a reader returned breaks the
/// MarkerTrial contract: one position matrix per label, every matrix with
/// frameCount() columns, unique labels, and the NaN rule.
void checkTrial(const MarkerTrial& trial, NanRule nanRule);

/// The same for a C3dFile: points, residuals and labels agree in count, and
/// every matrix has frameCount() columns.
void checkC3dFile(const C3dFile& file);

}  // namespace jointkin::fuzz
