// Wide CSV export of a marker trial, the inverse of csv_reader.cpp.
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include "jointkin/error.h"
#include "jointkin/trial_io.h"

namespace jointkin {
namespace {

// Closest mm value whose conversion to metres, as the readers do it
// (value * metresPer(mm)), gives back x_m exactly; x_m / 1e-3 when none does.
double findExactMillimetres(double x_m) {
    const double perMm = metresPer(LengthUnit::Millimetre);
    const double guess = x_m / perMm;
    if (guess * perMm == x_m) return guess;
    double up = guess, down = guess;
    for (int k = 0; k < 4; ++k) {
        up = std::nextafter(up, std::numeric_limits<double>::infinity());
        if (up * perMm == x_m) return up;
        down = std::nextafter(down, -std::numeric_limits<double>::infinity());
        if (down * perMm == x_m) return down;
    }
    return guess;
}

// A header field, quoted when it holds a comma, a quote or outer blanks.
std::string quoteCsvField(const std::string& text) {
    const bool needsQuotes =
        text.find_first_of(",\"") != std::string::npos ||
        (!text.empty() && (std::isspace(static_cast<unsigned char>(text.front())) ||
                           std::isspace(static_cast<unsigned char>(text.back()))));
    if (!needsQuotes) return text;
    std::string quoted = "\"";
    for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

void writeTrialCsv(const MarkerTrial& trial, const std::string& path) {
    for (const std::string& label : trial.labels)
        if (label.find_first_of("\r\n") != std::string::npos)
            throw Error({path, 0, label, -1},
                        "a marker label with a line break cannot be a CSV column");
    std::unique_ptr<std::FILE, FileCloser> out(std::fopen(path.c_str(), "wb"));
    if (!out)
        throw Error({path, 0, "", -1},
                    std::string("cannot write the file: ") + std::strerror(errno));
    std::string text = "time";
    for (const std::string& label : trial.labels)
        for (const char* axis : {"_X", "_Y", "_Z"}) text += "," + quoteCsvField(label + axis);
    text += "\n";
    std::fputs(text.c_str(), out.get());
    char number[40];
    for (long f = 0; f < trial.frameCount(); ++f) {
        text.clear();
        std::snprintf(number, sizeof number, "%.17g", trial.time_s[f]);
        text += number;
        for (const Eigen::Matrix3Xd& p : trial.positions)
            for (Eigen::Index c = 0; c < 3; ++c) {
                text += ',';
                const double x_m = p(c, f);
                if (std::isnan(x_m)) continue;  // empty field = missing
                std::snprintf(number, sizeof number, "%.17g", findExactMillimetres(x_m));
                text += number;
            }
        text += '\n';
        std::fputs(text.c_str(), out.get());
    }
    const bool failed = std::ferror(out.get()) != 0;
    if (std::fclose(out.release()) != 0 || failed)
        throw Error({path, 0, "", -1},
                    std::string("writing the file failed: ") + std::strerror(errno));
}
}  // namespace jointkin
