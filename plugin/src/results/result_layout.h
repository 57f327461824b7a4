// The root of a result file (docs/hdf5-layout.md), shared by the writer, the
// index reader and the merge: its attributes are written and checked here.
#pragma once

#include <string>

#include "results/hdf5_util.h"

namespace jointkin {

/// Writes the root attributes: format name and version, program, creation
/// time (UTC) and units.
void writeRootAttributes(const h5::Location& root, const std::string& angleUnit);

/// Opens a result file read-only. Error naming it if it is not HDF5, not a
/// jointkin result file, or of another major version.
h5::Handle openResultFile(const std::string& path);

}  // namespace jointkin
