#include "run_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "commands.h"

namespace jointkin::cli {
namespace {

void printAngleRow(const char* label, const JointAngles& angles, long frame, const AngleSetDef& set,
                   double scale) {
    std::printf("    %-14s", label);
    for (int c = 0; c < 3; ++c)
        std::printf(" %s %8.2f", set.angles[c].name.c_str(), angles.sets[0](frame, c) * scale);
    std::printf("\n");
}

}  // namespace

void printSummary(const Model& model, const SubjectResult& subject, AngleUnit angleUnit) {
    const double scale = 1 / radiansPer(angleUnit);
    const char* unit = toString(angleUnit);
    std::printf("subject %s: static posture from %s\n", subject.id.c_str(),
                subject.staticSource.path.c_str());
    for (size_t j = 0; j < model.joints.size(); ++j) {
        const AngleSetDef& set = model.joints[j].angleSets[0];
        std::printf("  %s (%s, %s, %s):\n", model.joints[j].name.c_str(), set.name.c_str(),
                    set.convention->describeBriefly().c_str(), unit);
        printAngleRow("static", subject.calibration.staticAngles[j], 0, set, scale);
    }
    for (const TrialResult& trial : subject.trials) {
        const long n = trial.markers->frameCount();
        std::printf("trial %s: %ld frames, %.3f s to %.3f s\n", trial.name.c_str(), n,
                    trial.markers->time_s.front(), trial.markers->time_s.back());
        for (size_t j = 0; j < model.joints.size(); ++j) {
            const JointDef& joint = model.joints[j];
            const TrialAngleSummary::Joint& angles = trial.summary.joints[j];
            std::printf("  %s: %ld of %ld frames valid\n", joint.name.c_str(), angles.validFrames,
                        n);
            for (size_t k = 0; k < joint.angleSets.size(); ++k) {
                const AngleSetDef& set = joint.angleSets[k];
                std::printf("    %s (%s, %s):\n", set.name.c_str(),
                            set.convention->describeBriefly().c_str(), unit);
                for (int c = 0; c < 3; ++c) {
                    const TrialAngleSummary::Column& column = angles.sets[k][c];
                    if (column.maxFrame < 0) {
                        std::printf("      %-18s no valid frame\n", set.angles[c].name.c_str());
                        continue;
                    }
                    std::printf("      %-18s min %8.2f  peak %8.2f at %.3f s\n",
                                set.angles[c].name.c_str(), column.min * scale, column.max * scale,
                                trial.markers->time_s[column.maxFrame]);
                }
            }
        }
    }
}

int reportRun(const RunReport& report, const std::string& outputPath, bool quiet) {
    const int failed = report.countFailed();
    for (const SubjectOutcome& s : report.subjects)
        if (!s.ok)
            std::fprintf(stderr, "jointkin: subject %s failed: %s\n", s.id.c_str(),
                         s.error.c_str());
    int resumed = 0;
    std::map<std::string, int> reasons;  // why earlier subjects were computed again
    for (const SubjectOutcome& s : report.subjects) {
        resumed += s.resumed ? 1 : 0;
        if (!s.notResumedBecause.empty()) ++reasons[s.notResumedBecause];
    }
    if ((resumed > 0 || !reasons.empty()) && !quiet) {
        std::string line = std::to_string(resumed) + " subjects taken from an earlier run";
        if (resumed > 0) line += " (--redo computes them again)";
        for (const auto& [reason, count] : reasons)
            line += "; " + std::to_string(count) + " recomputed: " + reason;
        std::printf("%s\n", line.c_str());
    }
    if (failed == static_cast<int>(report.subjects.size())) {
        std::fprintf(stderr, "jointkin: error: no subject succeeded; nothing was written\n");
        return kExitFailed;
    }
    if (!quiet)
        std::printf("wrote %s: %d of %zu subjects, %ld frames in %.2f s\n", outputPath.c_str(),
                    static_cast<int>(report.subjects.size()) - failed, report.subjects.size(),
                    report.frames, report.seconds);
    return failed > 0 ? kExitPartial : kExitOk;
}

}  // namespace jointkin::cli
