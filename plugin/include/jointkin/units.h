// Units at the boundary. Inside the library everything is metres and radians;
// values are converted once on input and once on output.
#pragma once

#include <optional>
#include <string>

namespace jointkin {

enum class LengthUnit { Millimetre, Centimetre, Metre };
enum class AngleUnit { Degree, Radian };

/// Accepts "mm", "cm", "m" (and the spelled-out names, any case).
/// Returns nullopt for anything else so the caller can name the file.
std::optional<LengthUnit> parseLengthUnit(const std::string& text);
std::optional<AngleUnit> parseAngleUnit(const std::string& text);

/// Metres per one of `unit`: 0.001 for mm.
double metresPer(LengthUnit unit);
/// Radians per one of `unit`.
double radiansPer(AngleUnit unit);

/// "mm", "cm", "m"; "deg", "rad".
const char* toString(LengthUnit unit);
const char* toString(AngleUnit unit);

}  // namespace jointkin
