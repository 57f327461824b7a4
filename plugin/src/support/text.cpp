#include "support/text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <system_error>
#include <utility>

namespace jointkin::text {

bool isWhitespace(char c) {
    return kWhitespace.find(c) != std::string_view::npos;
}

std::string trim(std::string_view text, std::string_view blanks) {
    const size_t first = text.find_first_not_of(blanks);
    if (first == std::string_view::npos) return "";
    return std::string(text.substr(first, text.find_last_not_of(blanks) - first + 1));
}

std::string removeWhitespace(std::string text) {
    text.erase(std::remove_if(text.begin(), text.end(), isWhitespace), text.end());
    return text;
}

std::string toLower(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
}

std::string toUpper(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    return text;
}

bool equalsIgnoringCase(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) ==
                      std::tolower(static_cast<unsigned char>(y));
           });
}

size_t calcEditDistance(std::string_view a, std::string_view b) {
    // One row of the Wagner-Fischer table at a time: row[j] = distance of
    // the current prefix of a to b[0, j).
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t above = row[j];
            const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                              std::tolower(static_cast<unsigned char>(b[j - 1]));
            row[j] = std::min({above + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

std::vector<std::string> findNearestNames(std::string_view name,
                                          const std::vector<std::string>& candidates,
                                          size_t count) {
    const size_t limit = name.size() <= 3 ? 1 : std::max<size_t>(2, name.size() / 3);
    std::vector<std::pair<size_t, size_t>> near;  // (distance, candidate index)
    for (size_t k = 0; k < candidates.size(); ++k) {
        const size_t d = calcEditDistance(name, candidates[k]);
        if (d <= limit) near.emplace_back(d, k);
    }
    std::stable_sort(near.begin(), near.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<std::string> names;
    for (size_t k = 0; k < near.size() && k < count; ++k)
        names.push_back(candidates[near[k].second]);
    return names;
}

namespace {
// from_chars over the whole field; it rejects a leading '+', so skip one.
template <class T>
std::optional<T> parseWhole(std::string_view field) {
    const char* begin = field.data();
    const char* end = field.data() + field.size();
    if (begin != end && *begin == '+') ++begin;
    T value{};
    const std::from_chars_result result = std::from_chars(begin, end, value);
    if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
    return value;
}
}  // namespace

std::optional<double> parseNumber(std::string_view field) {
    const std::optional<double> value = parseWhole<double>(field);
    if (!value || !std::isfinite(*value)) return std::nullopt;
    return value;
}

std::optional<long> parseInteger(std::string_view field) {
    return parseWhole<long>(field);
}

double findPrintedResolution(std::string_view number) {
    const size_t exponentAt = number.find_first_of("eE");
    const std::string_view mantissa = number.substr(0, exponentAt);
    const size_t point = mantissa.find('.');
    const long decimals =
        point == std::string_view::npos ? 0 : static_cast<long>(mantissa.size() - point - 1);
    const long exponent = exponentAt == std::string_view::npos
                              ? 0
                              : parseInteger(number.substr(exponentAt + 1)).value_or(0);
    return std::pow(10.0, static_cast<double>(exponent - decimals));
}

std::string formatNumber(double value) {
    std::ostringstream out;
    out.precision(10);
    out << value;
    return out.str();
}

bool isMissingField(std::string_view field) {
    return field.empty() || equalsIgnoringCase(field, "nan") || equalsIgnoringCase(field, "-nan");
}

}  // namespace jointkin::text
