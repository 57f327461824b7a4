// Running a setup: every subject calibrated on its static trial, every trial
// computed and written to one HDF5 file. A subject that fails (bad file,
// missing marker) is recorded with its error and the others go on.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "jointkin/result_file.h"
#include "jointkin/setup.h"

namespace jointkin {

struct SubjectOutcome {
    std::string id;
    bool ok = false;
    std::string error;  ///< the Error's message when !ok
};

struct RunReport {
    std::vector<SubjectOutcome> subjects;
    long frames = 0;  ///< dynamic frames computed
    double seconds = 0;
    int countFailed() const;
};

struct RunCallbacks {
    /// Frames done of a trial of a subject.
    std::function<void(const std::string& subject, const std::string& trial, long done, long total)>
        progress;
    /// A subject finished; `result` holds its calibration and trials.
    std::function<void(const SubjectResult& result)> subjectDone;
    /// Something the user should know that does not stop the run.
    std::function<void(const std::string& message)> warn;
};

/// Runs `setup` into setup.outputPath. Throws Error for problems that stop the
/// whole run (output file cannot be created); subject problems are reported
/// in the RunReport and in the file. When every subject failed, no file is
/// written.
RunReport runSetup(const Setup& setup, const std::string& commandLine,
                   const RunCallbacks& callbacks);

/// Reads one trial file as the setup says: unit, lab axes, marker names,
/// gap filling and filtering.
MarkerTrial readSetupTrial(const Setup& setup, const SubjectSpec& subject, const std::string& path,
                           const RunCallbacks& callbacks);

}  // namespace jointkin
