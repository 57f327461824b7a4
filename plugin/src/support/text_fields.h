// Small text helpers shared by the text-format readers (TRC, CSV); private to
// the library.
#pragma once

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>

namespace jointkin::text {

inline bool isBlankChar(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

inline std::string trimBlanks(const std::string& text) {
    const auto first = std::find_if_not(text.begin(), text.end(), isBlankChar);
    const auto last = std::find_if_not(text.rbegin(), text.rend(), isBlankChar).base();
    return first < last ? std::string(first, last) : std::string();
}

inline bool equalsIgnoringCase(const std::string& a, const std::string& b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) ==
                      std::tolower(static_cast<unsigned char>(y));
           });
}

/// A finite number filling the whole field (locale independent), or nullopt.
inline std::optional<double> parseNumber(const std::string& field) {
    const char* begin = field.data();
    const char* end = field.data() + field.size();
    if (begin != end && *begin == '+') ++begin;  // from_chars rejects a leading '+'
    double value = 0;
    const std::from_chars_result result = std::from_chars(begin, end, value);
    if (result.ec != std::errc() || result.ptr != end || !std::isfinite(value)) return std::nullopt;
    return value;
}

/// Blank, "NaN" or "-nan" (any case): a missing sample.
inline bool isMissingField(const std::string& field) {
    return field.empty() || equalsIgnoringCase(field, "nan") || equalsIgnoringCase(field, "-nan");
}

}  // namespace jointkin::text
