// Numeric constants shared by the library; private to it.
#pragma once

#include <SimTKcommon/Constants.h>

#include <limits>

namespace jointkin {

/// A value that is not there: a marker not seen, an angle not defined.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// pi as SimTK::Pi holds it (SimTKcommon defines that as (Real)SimTK_PI), but
/// a constant of the compile: SimTK::Pi is a variable of libSimTKcommon.so,
/// whose loading (with LAPACK, BLAS and gfortran) the tool then needs for
/// nothing else.
inline constexpr double kPi = static_cast<double>(SimTK_PI);

}  // namespace jointkin
