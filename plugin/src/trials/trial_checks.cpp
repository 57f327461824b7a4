// Trial summaries, static-trial checks, CSV export and lab-axes rotation.
#include "jointkin/trial_checks.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

#include "jointkin/error.h"

namespace jointkin {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string toLower(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
}

// "%.3g" of a length: "412", "0.00053".
std::string formatLength(double value_m) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", value_m);
    return text;
}

// A point of the static posture (metres, Gcs): a landmark (midpoint or
// weighted point of earlier points, as calibration evaluates it) or a marker. Landmarks shadow
// markers, as in calibration. nullopt when the point or a part of it is absent or NaN.
class StaticPoints {
  public:
    StaticPoints(const Model& model, const MarkerTrial& trial) : model_(model), trial_(trial) {
        for (const LandmarkDef& l : model.landmarks) {
            // Midpoints and weighted points only: the others (offsets in a
            // segment frame, hip regressions) need calibration; distances to
            // them are not checked here.
            const bool weighted = l.kind == LandmarkDef::Kind::WeightedPoint;
            if (l.points.empty() || (l.kind != LandmarkDef::Kind::Midpoint && !weighted)) {
                landmarks_.push_back(std::nullopt);
                continue;
            }
            std::optional<SimTK::Vec3> sum = SimTK::Vec3(0);
            for (size_t k = 0; k < l.points.size(); ++k) {
                const std::optional<SimTK::Vec3> point = find(l.points[k]);
                if (!point) {
                    sum.reset();
                    break;
                }
                *sum +=
                    (weighted ? l.weights[k] : 1.0 / static_cast<double>(l.points.size())) * *point;
            }
            landmarks_.push_back(sum);
        }
    }

    std::optional<SimTK::Vec3> find(const std::string& name) const {
        const int l = model_.findLandmark(name);
        if (l >= 0 && l < static_cast<int>(landmarks_.size())) return landmarks_[l];
        const int m = trial_.findMarker(name);
        if (m < 0 || trial_.positions[m].cols() < 1) return std::nullopt;
        const Eigen::Vector3d p = trial_.positions[m].col(0);
        if (!p.allFinite()) return std::nullopt;
        return SimTK::Vec3(p.x(), p.y(), p.z());
    }

  private:
    const Model& model_;
    const MarkerTrial& trial_;
    std::vector<std::optional<SimTK::Vec3>> landmarks_;
};

// The unit other than `readAs` that would put `distance_m` inside [lo, hi],
// the one closest to the middle of the range (on a log scale) if several do.
std::optional<LengthUnit> findLikelyUnit(double distance_m, LengthUnit readAs, double lo,
                                         double hi) {
    std::optional<LengthUnit> best;
    double bestScore = std::numeric_limits<double>::infinity();
    const double middle = std::sqrt(lo * hi);
    for (LengthUnit u : {LengthUnit::Millimetre, LengthUnit::Centimetre, LengthUnit::Metre}) {
        if (u == readAs) continue;
        const double scaled_m = distance_m * metresPer(u) / metresPer(readAs);
        if (!(scaled_m >= lo && scaled_m <= hi)) continue;
        const double score = std::abs(std::log(scaled_m / middle));
        if (score < bestScore) best = u, bestScore = score;
    }
    return best;
}

// One distance that is outside its plausible range.
struct Implausible {
    std::string from, to, role;
    double distance_m, lo, hi;
};

std::string describeUnitSource(const std::string& source) {
    if (source == "file") return "declared by the file";
    if (source.empty()) return "unit source unknown";
    return "given by " + source;
}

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

// Axis letter with optional sign, e.g. "-z": the signed unit row of R_NewOld.
std::optional<SimTK::Vec3> parseSignedAxis(std::string token) {
    token.erase(std::remove_if(token.begin(), token.end(),
                               [](unsigned char c) { return std::isspace(c) != 0; }),
                token.end());
    double sign = 1;
    if (!token.empty() && (token[0] == '-' || token[0] == '+')) {
        sign = token[0] == '-' ? -1 : 1;
        token.erase(0, 1);
    }
    if (token.size() != 1) return std::nullopt;
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(token[0])));
    if (c < 'x' || c > 'z') return std::nullopt;
    SimTK::Vec3 row(0);
    row[c - 'x'] = sign;
    return row;
}

}  // namespace

TrialFormat findTrialFormat(const std::string& path) {
    const std::string extension = toLower(std::filesystem::path(path).extension().string());
    if (extension == ".c3d") return TrialFormat::C3d;
    if (extension == ".trc") return TrialFormat::Trc;
    if (extension == ".csv") return TrialFormat::Csv;
    if (extension == ".mat") return TrialFormat::Mat;
    return TrialFormat::Unknown;
}

const char* toString(TrialFormat format) {
    switch (format) {
        case TrialFormat::C3d:
            return "C3D";
        case TrialFormat::Trc:
            return "OpenSim TRC";
        case TrialFormat::Csv:
            return "CSV (wide)";
        case TrialFormat::Mat:
            return "MATLAB .mat";
        case TrialFormat::Unknown:
            break;
    }
    return "unknown";
}

bool canDeclareUnit(TrialFormat format) {
    return format != TrialFormat::Csv;
}

TrialSummary calcTrialSummary(const MarkerTrial& trial) {
    TrialSummary s;
    s.sourceFile = trial.sourceFile;
    s.format = findTrialFormat(trial.sourceFile);
    s.labels = trial.labels;
    s.frameCount = trial.frameCount();
    s.fileUnit = trial.fileUnit;
    s.unitSource = trial.unitSource;
    s.firstTime_s = trial.time_s.empty() ? kNaN : trial.time_s.front();
    s.lastTime_s = trial.time_s.empty() ? kNaN : trial.time_s.back();
    s.rate_hz = kNaN;
    if (trial.time_s.size() >= 2) {
        std::vector<double> steps_s(trial.time_s.size() - 1);
        for (size_t f = 0; f + 1 < trial.time_s.size(); ++f)
            steps_s[f] = trial.time_s[f + 1] - trial.time_s[f];
        const size_t half = steps_s.size() / 2;
        std::nth_element(steps_s.begin(), steps_s.begin() + static_cast<long>(half), steps_s.end());
        double median_s = steps_s[half];
        if (steps_s.size() % 2 == 0) {
            const double below =
                *std::max_element(steps_s.begin(), steps_s.begin() + static_cast<long>(half));
            median_s = (median_s + below) / 2;
        }
        if (median_s > 0) s.rate_hz = 1 / median_s;
    }
    for (const Eigen::Matrix3Xd& p : trial.positions) {
        long missing = 0;
        for (Eigen::Index f = 0; f < p.cols(); ++f) missing += p.col(f).hasNaN() ? 1 : 0;
        s.missingSamples.push_back(missing);
    }
    return s;
}

std::vector<MarkerSpread> calcStaticSpread(const MarkerTrial& trial) {
    std::vector<MarkerSpread> spreads;
    for (int m = 0; m < trial.markerCount(); ++m) {
        const Eigen::Matrix3Xd& p = trial.positions[m];
        MarkerSpread s;
        s.label = trial.labels[m];
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (Eigen::Index f = 0; f < p.cols(); ++f) {
            if (p.col(f).hasNaN()) continue;
            sum += p.col(f);
            ++s.validFrames;
        }
        if (s.validFrames == 0) {
            s.rms_m = s.max_m = kNaN;
            spreads.push_back(s);
            continue;
        }
        const Eigen::Vector3d mean = sum / static_cast<double>(s.validFrames);
        double sumSquares = 0;
        for (Eigen::Index f = 0; f < p.cols(); ++f) {
            if (p.col(f).hasNaN()) continue;
            const double d2 = (p.col(f) - mean).squaredNorm();
            sumSquares += d2;
            s.max_m = std::max(s.max_m, std::sqrt(d2));
        }
        s.rms_m = std::sqrt(sumSquares / static_cast<double>(s.validFrames));
        spreads.push_back(s);
    }
    return spreads;
}

void checkLengthPlausibility(const Model& model, const MarkerTrial& staticTrial) {
    if (staticTrial.frameCount() == 0) return;  // calibration reports an empty trial
    const MarkerTrial posture =
        staticTrial.frameCount() == 1 ? staticTrial : calcStaticMean(staticTrial);
    const StaticPoints points(model, posture);
    ErrorCollector problems;
    for (const SegmentDef& segment : model.segments) {
        std::vector<Implausible> found;
        const auto check = [&](const std::string& a, const std::string& b, const std::string& role,
                               double lo, double hi) {
            const std::optional<SimTK::Vec3> pa = points.find(a), pb = points.find(b);
            if (!pa || !pb) return;
            const double d = (*pb - *pa).norm();
            if (!(d >= lo && d <= hi)) found.push_back({a, b, role, d, lo, hi});
        };
        const AxisDef& primary = segment.anatomical.primary;
        check(primary.from, primary.to,
              std::string("anatomical primary axis ") + toChar(primary.label), kMinPrimaryAxis_m,
              kMaxPrimaryAxis_m);
        if (segment.technical) {
            const std::vector<std::string>& cluster = segment.technical->markerNames();
            for (size_t i = 0; i < cluster.size(); ++i)
                for (size_t j = i + 1; j < cluster.size(); ++j)
                    check(cluster[i], cluster[j], "technical-frame cluster", kMinClusterEdge_m,
                          kMaxClusterEdge_m);
        }
        if (found.empty()) continue;
        const Implausible& first = found.front();
        const LengthUnit readAs = posture.fileUnit;
        const std::optional<LengthUnit> likely =
            findLikelyUnit(first.distance_m, readAs, first.lo, first.hi);
        std::string what = formatLength(first.distance_m) + " m between " + first.from + " and " +
                           first.to + " (" + first.role + "; a human one spans " +
                           formatLength(first.lo) + " m to " + formatLength(first.hi) +
                           " m): the file was read as " + toString(readAs) + " (" +
                           describeUnitSource(posture.unitSource) + ")";
        what += likely ? std::string("; is it in ") + toString(*likely) + "?"
                       : std::string(
                             "; no unit (mm, cm, m) makes it a human length: check "
                             "the labels of these points");
        if (found.size() > 1)
            what += " (" + std::to_string(found.size() - 1) + " more distance" +
                    (found.size() > 2 ? "s" : "") + " of this segment are implausible too)";
        problems.add({posture.sourceFile, 0, "segment '" + segment.name + "'", -1}, what);
    }
    problems.throwIfAny();
}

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
    for (int f = 0; f < trial.frameCount(); ++f) {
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

void applyLabRotation(MarkerTrial& trial, const SimTK::Rotation& R_NewOld) {
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) R(i, j) = R_NewOld[i][j];
    for (Eigen::Matrix3Xd& p : trial.positions)
        for (Eigen::Index f = 0; f < p.cols(); ++f) {
            if (p.col(f).hasNaN()) {
                p.col(f).setConstant(kNaN);
                continue;
            }
            const Eigen::Vector3d p_Old = p.col(f);
            p.col(f) = R * p_Old;
        }
}

std::optional<SimTK::Rotation> parseLabAxes(const std::string& spec) {
    std::string text = toLower(spec);
    text.erase(std::remove_if(text.begin(), text.end(),
                              [](unsigned char c) { return std::isspace(c) != 0; }),
               text.end());
    if (text == "z-up") return SimTK::Rotation();
    if (text == "y-up") text = "x,-z,y";
    std::array<SimTK::Vec3, 3> rows;
    size_t start = 0;
    for (int k = 0; k < 3; ++k) {
        const size_t comma = text.find(',', start);
        if ((k < 2) != (comma != std::string::npos)) return std::nullopt;  // not 3 parts
        const std::optional<SimTK::Vec3> row = parseSignedAxis(text.substr(start, comma - start));
        if (!row) return std::nullopt;
        rows[static_cast<size_t>(k)] = *row;
        start = comma + 1;
    }
    SimTK::Mat33 m;
    for (int i = 0; i < 3; ++i) m[i] = rows[static_cast<size_t>(i)].transpose();
    // A repeated axis gives a zero determinant, a mirror -1.
    if (SimTK::det(m) != 1) return std::nullopt;
    SimTK::Rotation R_NewOld;
    R_NewOld.setRotationFromMat33TrustMe(m);
    return R_NewOld;
}

}  // namespace jointkin
