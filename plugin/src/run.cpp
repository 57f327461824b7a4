// Running a setup, subject by subject.
#include "jointkin/run.h"

#include <chrono>
#include <cmath>
#include <future>
#include <sstream>

#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/signal.h"
#include "jointkin/trial_checks.h"
#include "jointkin/trial_io.h"

namespace jointkin {
namespace {

/// Markers of a static trial moving more than this are reported.
constexpr double kStaticSpreadWarning_m = 0.005;

std::string formatMillimetres(double metres) {
    std::ostringstream out;
    out.precision(3);
    out << metres * 1000 << " mm";
    return out.str();
}

// Processing notes of one trial, as numeric attributes.
std::vector<std::pair<std::string, double>> processTrial(const Setup& setup, MarkerTrial& trial,
                                                         const RunCallbacks& callbacks) {
    std::vector<std::pair<std::string, double>> notes;
    const ProcessingSpec& p = setup.processing;
    if (p.gapFillMaxFrames > 0) {
        const GapFillReport report = fillGaps(trial, p.gapFillMaxFrames);
        long filled = 0, left = 0;
        for (const MarkerGapFill& m : report.markers) {
            filled += m.framesFilled;
            left += m.framesLeft;
        }
        notes.insert(notes.end(), {{"gap_fill_max_frames", static_cast<double>(p.gapFillMaxFrames)},
                                   {"gap_fill_frames_filled", static_cast<double>(filled)},
                                   {"gap_fill_frames_left", static_cast<double>(left)}});
    }
    if (p.lowpassCutoff_hz > 0 && trial.frameCount() > 1) {
        const double rate = calcTrialSummary(trial).rate_hz;
        const LowpassReport report =
            calcButterworthLowpass(trial, p.lowpassCutoff_hz, p.lowpassOrder, rate);
        const MarkerLowpass total = report.calcTotal();
        if (total.framesUnfiltered > 0 && callbacks.warn)
            callbacks.warn(trial.sourceFile + ": " + std::to_string(total.framesUnfiltered) +
                           " valid frames lie in runs too short to filter and are left unfiltered");
        notes.insert(notes.end(),
                     {{"lowpass_cutoff_hz", p.lowpassCutoff_hz},
                      {"lowpass_order", static_cast<double>(p.lowpassOrder)},
                      {"lowpass_rate_hz", rate},
                      {"lowpass_frames_unfiltered", static_cast<double>(total.framesUnfiltered)}});
    }
    return notes;
}

// Checksums of a subject's files, on the second core while the first reads.
std::future<std::vector<std::string>> startChecksums(const SubjectSpec& subject) {
    std::vector<std::string> paths = {subject.staticPath};
    for (const TrialSpec& t : subject.trials) paths.push_back(t.path);
    return std::async(std::launch::async, [paths] {
        std::vector<std::string> digests;
        for (const std::string& path : paths) {
            try {
                digests.push_back(calcFileSha256(path));
            } catch (const Error&) {
                digests.push_back("");  // the reader reports the unreadable file
            }
        }
        return digests;
    });
}

}  // namespace

int RunReport::countFailed() const {
    int failed = 0;
    for (const SubjectOutcome& s : subjects) failed += s.ok ? 0 : 1;
    return failed;
}

MarkerTrial readSetupTrial(const Setup& setup, const SubjectSpec& subject, const std::string& path,
                           const RunCallbacks& callbacks) {
    TrialReadOptions options;
    options.unit = setup.inputUnit;
    options.unitSource = setup.sourceFile.empty() ? "--units option" : "setup " + setup.sourceFile;
    MarkerTrial trial = readTrial(path, options);
    applyLabRotation(trial, setup.R_LabFile);
    applyMarkerMap(trial, setup.markerMap);
    applyMarkerMap(trial, subject.markerMap);
    (void)callbacks;
    return trial;
}

RunReport runSetup(const Setup& setup, const std::string& commandLine,
                   const RunCallbacks& callbacks) {
    const auto start = std::chrono::steady_clock::now();
    ResultOptions options;
    options.angleUnit = setup.angleUnit;
    options.writePoses = setup.writePoses;
    options.commandLine = commandLine;
    options.setupText = setup.sourceText;
    ResultFile out(setup.outputPath, setup.model,
                   {setup.modelFile, calcSha256(setup.model.sourceText)}, options);
    RunReport report;
    for (const SubjectSpec& spec : setup.subjects) {
        SubjectOutcome outcome{spec.id, false, ""};
        try {
            std::future<std::vector<std::string>> checksums = startChecksums(spec);
            MarkerTrial staticTrial = readSetupTrial(setup, spec, spec.staticPath, callbacks);
            checkLengthPlausibility(setup.model, staticTrial);
            if (callbacks.warn && staticTrial.frameCount() > 1)
                for (const MarkerSpread& s : calcStaticSpread(staticTrial))
                    if (s.max_m > kStaticSpreadWarning_m)
                        callbacks.warn(spec.staticPath + ": marker '" + s.label + "' moves up to " +
                                       formatMillimetres(s.max_m) + " (RMS " +
                                       formatMillimetres(s.rms_m) + ") during the static trial");
            SubjectResult subject;
            subject.id = spec.id;
            subject.staticMarkers = &staticTrial;
            subject.calibration = calcCalibration(setup.model, staticTrial);
            std::vector<MarkerTrial> trials;
            trials.reserve(spec.trials.size());
            for (const TrialSpec& t : spec.trials) {
                trials.push_back(readSetupTrial(setup, spec, t.path, callbacks));
                TrialResult trial;
                trial.name = t.name;
                trial.processing = processTrial(setup, trials.back(), callbacks);
                trial.markers = &trials.back();
                trial.kinematics = calcTrialKinematics(
                    setup.model, subject.calibration, trials.back(), [&](long done, long total) {
                        if (callbacks.progress) callbacks.progress(spec.id, t.name, done, total);
                    });
                report.frames += trials.back().frameCount();
                subject.trials.push_back(std::move(trial));
            }
            const std::vector<std::string> digests = checksums.get();
            subject.staticSource = {spec.staticPath, digests[0]};
            for (size_t t = 0; t < subject.trials.size(); ++t)
                subject.trials[t].source = {spec.trials[t].path, digests[1 + t]};
            out.writeSubject(subject);
            outcome.ok = true;
            if (callbacks.subjectDone) callbacks.subjectDone(subject);
        } catch (const Error& e) {
            outcome.error = e.what();
            out.writeFailedSubject(spec.id, outcome.error);
        }
        report.subjects.push_back(outcome);
    }
    // A run in which no subject succeeded produced nothing worth a file.
    if (report.countFailed() < static_cast<int>(report.subjects.size())) out.commit();
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
}

}  // namespace jointkin
