// Writing C3D files (c3d_reader.h describes the format and C3dFile).
#pragma once

#include <string>

#include "jointkin/c3d_reader.h"

namespace jointkin {

/// Writes `file` as an Intel C3D with float storage: header, POINT, ANALOG
/// and EVENT groups (LABELS2 ... beyond 255 points), header events (the first
/// 18, labels cut to 4 characters) and the data. Missing samples (any NaN
/// coordinate) are written as 0, 0, 0 with residual -1; labelSubjects are put
/// back as prefixes. Residuals are stored as multiples of |scale| (0..255).
/// Throws Error naming `path` when the content does not fit the format.
void writeC3dFile(const std::string& path, const C3dFile& file);

}  // namespace jointkin
