#include "jointkin/units.h"

#include <SimTKcommon.h>

#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {

std::optional<LengthUnit> parseLengthUnit(const std::string& text) {
    const std::string t = text::toLower(text);
    if (t == "mm" || t == "millimetre" || t == "millimeter" || t == "millimetres" ||
        t == "millimeters")
        return LengthUnit::Millimetre;
    if (t == "cm" || t == "centimetre" || t == "centimeter" || t == "centimetres" ||
        t == "centimeters")
        return LengthUnit::Centimetre;
    if (t == "m" || t == "metre" || t == "meter" || t == "metres" || t == "meters")
        return LengthUnit::Metre;
    return std::nullopt;
}

std::optional<AngleUnit> parseAngleUnit(const std::string& text) {
    const std::string t = text::toLower(text);
    if (t == "deg" || t == "degree" || t == "degrees") return AngleUnit::Degree;
    if (t == "rad" || t == "radian" || t == "radians") return AngleUnit::Radian;
    return std::nullopt;
}

double metresPer(LengthUnit unit) {
    switch (unit) {
        case LengthUnit::Millimetre:
            return 1e-3;
        case LengthUnit::Centimetre:
            return 1e-2;
        case LengthUnit::Metre:
            return 1.0;
    }
    return 1.0;
}

double radiansPer(AngleUnit unit) {
    return unit == AngleUnit::Degree ? kPi / 180 : 1.0;
}

const char* toString(LengthUnit unit) {
    switch (unit) {
        case LengthUnit::Millimetre:
            return "mm";
        case LengthUnit::Centimetre:
            return "cm";
        case LengthUnit::Metre:
            return "m";
    }
    return "m";
}

const char* toString(AngleUnit unit) {
    return unit == AngleUnit::Degree ? "deg" : "rad";
}

}  // namespace jointkin
