// Text helpers for the readers and the document validator; private to the
// library. All of them are locale independent and treat text as ASCII.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace jointkin::text {

/// White space as std::isspace sees it in the C locale.
inline constexpr std::string_view kWhitespace = " \t\n\v\f\r";
/// What pads a text field in a binary format (C3D labels, MAT char
/// matrices): white space and NUL.
inline constexpr std::string_view kWhitespaceOrNul{" \t\n\v\f\r\0", 7};

bool isWhitespace(char c);

/// `text` without the leading and trailing characters found in `blanks`.
std::string trim(std::string_view text, std::string_view blanks = kWhitespace);
/// `text` with every white-space character taken out, e.g. "x, -z, y" -> "x,-z,y".
std::string removeWhitespace(std::string text);

std::string toLower(std::string text);
std::string toUpper(std::string text);
bool equalsIgnoringCase(std::string_view a, std::string_view b);

/// Edit distance (Levenshtein: insertions, deletions and substitutions, one
/// each) between `a` and `b`, ignoring case.
size_t calcEditDistance(std::string_view a, std::string_view b);
/// For "did you mean": the at most `count` entries of `candidates` nearest
/// to `name` by calcEditDistance(), nearest first (ties in candidate order),
/// leaving out those more than max(2, name.size() / 3) edits away (1 for a
/// name of up to 3 characters, where 2 edits make another name), so a name
/// like none of them gets no suggestion.
std::vector<std::string> findNearestNames(std::string_view name,
                                          const std::vector<std::string>& candidates,
                                          size_t count = 3);

/// A finite number filling the whole field, an optional leading '+'
/// allowed, or nullopt. White space around it is not part of a number: trim
/// first where a format allows it.
std::optional<double> parseNumber(std::string_view field);
/// A whole number filling the whole field, an optional leading '+' allowed,
/// or nullopt (also when it does not fit a long).
std::optional<long> parseInteger(std::string_view field);

/// One unit of the last digit of a printed number (a rounded value is off by
/// at most half of it): "0.017" -> 0.001, "1.5e-2" -> 0.001, "12" -> 1. For a
/// field parseNumber() accepts.
double findPrintedResolution(std::string_view number);

/// A number in a message: up to 10 significant digits, "0.1" rather than
/// "0.10000000000000001".
std::string formatNumber(double value);

/// Blank, "NaN" or "-nan" (any case): a missing sample in a text format.
bool isMissingField(std::string_view field);

}  // namespace jointkin::text
