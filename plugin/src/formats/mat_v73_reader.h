// MATLAB v7.3 .mat trials read through the HDF5 C API instead of matio.
#pragma once

#include <string>

#include "jointkin/trial_io.h"

namespace jointkin {

/// readMatTrial() for a file whose MAT header announces v7.3 (an HDF5 file
/// behind a 512-byte MATLAB preamble), with the same variables, rules and
/// messages. Reads the MATLAB_class attribute in whatever string padding the
/// writer chose: MATLAB writes it NULLTERM, h5py and hdf5storage NULLPAD,
/// which matio 1.5 misreads (it drops the last letter). Every HDF5 id is
/// closed on every path, errors included.
MarkerTrial readMatV73Trial(const std::string& path, const TrialReadOptions& options);

}  // namespace jointkin
