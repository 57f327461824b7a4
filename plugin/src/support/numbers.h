// Numeric constants shared by the library; private to it.
#pragma once

#include <limits>

namespace jointkin {

/// A value that is not there: a marker not seen, an angle not defined.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace jointkin
