// The import steps of a trial and their one order (trial_import.h).
#include "jointkin/trial_import.h"

#include <array>
#include <initializer_list>
#include <map>
#include <set>

#include "jointkin/error.h"
#include "jointkin/signal.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {
namespace {

// Axis letter with optional sign, e.g. "-z" (lower case, no white space: as
// parseLabAxes leaves it): the signed unit row of R_NewOld.
std::optional<SimTK::Vec3> parseSignedAxis(std::string token) {
    double sign = 1;
    if (!token.empty() && (token[0] == '-' || token[0] == '+')) {
        sign = token[0] == '-' ? -1 : 1;
        token.erase(0, 1);
    }
    if (token.size() != 1) return std::nullopt;
    const char c = token[0];
    if (c < 'x' || c > 'z') return std::nullopt;
    SimTK::Vec3 row(0);
    row[c - 'x'] = sign;
    return row;
}

}  // namespace

ImportedTrial importTrial(MarkerTrial trial, const ImportSpec& spec, const ImportWarning& warn) {
    ImportedTrial imported;
    imported.steps = {"read"};
    const auto record = [&](const char* step,
                            std::initializer_list<std::pair<std::string, double>> notes) {
        imported.steps.emplace_back(step);
        imported.processing.insert(imported.processing.end(), notes);
    };
    applyLabRotation(trial, spec.R_LabFile);
    record("lab_axes", {});
    applyMarkerMap(trial, spec.markerMap);
    record("marker_map", {});
    const ProcessingSpec& p = spec.processing;
    if (p.gapFillMaxFrames > 0) {
        const MarkerGapFill total = fillGaps(trial, p.gapFillMaxFrames).calcTotal();
        record("gap_fill", {{"gap_fill_max_frames", static_cast<double>(p.gapFillMaxFrames)},
                            {"gap_fill_frames_filled", static_cast<double>(total.framesFilled)},
                            {"gap_fill_frames_left", static_cast<double>(total.framesLeft)}});
    }
    if (p.lowpassCutoff_hz > 0 && trial.frameCount() > 1) {
        const double rate_hz = trial.findSampleRate();
        const MarkerLowpass total =
            applyLowpass(trial, p.lowpassCutoff_hz, p.lowpassOrder, rate_hz).calcTotal();
        if (total.framesUnfiltered > 0 && warn)
            warn(trial.sourceFile + ": " + std::to_string(total.framesUnfiltered) +
                 " valid frames lie in runs too short to filter and are left unfiltered");
        record("lowpass",
               {{"lowpass_cutoff_hz", p.lowpassCutoff_hz},
                {"lowpass_order", static_cast<double>(p.lowpassOrder)},
                {"lowpass_rate_hz", rate_hz},
                {"lowpass_frames_unfiltered", static_cast<double>(total.framesUnfiltered)}});
    }
    imported.trial = std::move(trial);
    return imported;
}

void applyMarkerMap(MarkerTrial& trial, const MarkerMap& map) {
    if (map.empty()) return;
    std::map<std::string, std::string> rename(map.begin(), map.end());
    for (std::string& label : trial.labels)
        if (const auto it = rename.find(label); it != rename.end()) label = it->second;
    std::set<std::string> seen;
    for (const std::string& label : trial.labels)
        if (!seen.insert(label).second)
            throw Error(ErrorContext{trial.sourceFile, 0, label, -1},
                        "after the marker map two markers of the trial are named '" + label + "'");
}

MarkerMap mergeMarkerMaps(const MarkerMap& first, const MarkerMap& then) {
    // Both maps as applyMarkerMap() reads them: the first entry of a label wins.
    const std::map<std::string, std::string> a(first.begin(), first.end());
    const std::map<std::string, std::string> b(then.begin(), then.end());
    MarkerMap merged;
    for (const auto& [from, to] : a) {
        const auto again = b.find(to);
        merged.emplace_back(from, again == b.end() ? to : again->second);
    }
    for (const auto& [from, to] : b)
        if (!a.count(from)) merged.emplace_back(from, to);
    return merged;
}

void applyLabRotation(MarkerTrial& trial, const SimTK::Rotation& R_NewOld) {
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) R(i, j) = R_NewOld[i][j];
    // The identity (z-up, the default) moves no value: only the NaN rule is
    // applied, so the pass reads the trial without writing it.
    const bool identity = R == Eigen::Matrix3d::Identity();
    for (Eigen::Matrix3Xd& p : trial.positions)
        for (Eigen::Index f = 0; f < p.cols(); ++f) {
            if (p.col(f).hasNaN()) {
                p.col(f).setConstant(kNaN);
                continue;
            }
            if (identity) continue;
            const Eigen::Vector3d p_Old = p.col(f);
            p.col(f) = R * p_Old;
        }
}

std::optional<SimTK::Rotation> parseLabAxes(const std::string& spec) {
    std::string text = text::removeWhitespace(text::toLower(spec));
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
