// C3D files (c3d.org). Placeholder: the reader is being written (issue 4).
#pragma once

#include "jointkin/trial_io.h"

namespace jointkin {
MarkerTrial readC3dTrial(const std::string& path, const TrialReadOptions& options);
}  // namespace jointkin
