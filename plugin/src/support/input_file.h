// The one check every input file passes before it is opened: trials,
// models, setups, XML includes and the files digested for provenance. Only
// regular files are read (a FIFO would block the read forever, /dev/zero
// would fill the memory), each kind up to a size limit (docs/inputs.md).
#pragma once

#include <cstdint>
#include <string>

#include "jointkin/error.h"

namespace jointkin {

enum class InputKind {
    Trial,     ///< a marker trial (C3D, TRC, CSV, MAT); limit JOINTKIN_MAX_TRIAL_MB
    Document,  ///< a model, setup or XML include; limit JOINTKIN_MAX_XML_MB
    Result,    ///< a jointkin result file read back (merge, resume); no size limit
};

/// The size limit of `kind` in bytes: the environment variable named above
/// (whole MiB, > 0) when it is set, else 4096 MiB for a trial, 64 MiB for a
/// document; a result file has none (a cohort's can be any size). An
/// unreadable value is an Error naming the variable.
std::uint64_t findInputSizeLimit(InputKind kind);

/// Throws Error at `where` (whose file should be `path` or the document that
/// names it) unless `path` is a regular file (a symlink to one is fine) no
/// larger than findInputSizeLimit(kind). Never blocks: a FIFO, device or
/// socket is refused by its type, before any open. Returns its size in bytes.
std::uint64_t checkInputFile(const std::string& path, InputKind kind, const ErrorContext& where);
/// The same with the error naming `path` itself.
std::uint64_t checkInputFile(const std::string& path, InputKind kind);

}  // namespace jointkin
