// Before a run computes anything: the output, its temporary and its lock
// file resolved and checked, so a run that cannot write its result stops at
// once with an Error naming the user's path and what to do
// (docs/output-safety.md).
#pragma once

#include <cstdint>
#include <string>

#include "jointkin/setup.h"

namespace jointkin {

/// Free space below which a run is refused before it starts: the file's
/// provenance and the first subject's groups need about this much.
constexpr std::uint64_t kMinimumFreeBytes = std::uint64_t(1) << 20;

/// Makes the output's folder if it is missing, then throws Error naming
/// setup.outputPath when: the output is a folder; the output, `tempPath` or
/// `lockPath` is the same file (device and inode) as an input (the setup,
/// its includes, a model and its includes, a static or dynamic trial); a
/// name is longer than the file system allows; the folder is not writable
/// or on a read-only file system; the file system has less free space than
/// kMinimumFreeBytes plus the documents the file stores.
void checkOutputPlace(const Setup& setup, const std::string& tempPath, const std::string& lockPath);

}  // namespace jointkin
