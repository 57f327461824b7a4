// One subject's work: read and check its static trial, calibrate, import
// and compute every trial, and checksum its files on the side.
#pragma once

#include <deque>
#include <memory>
#include <string>

#include "jointkin/run.h"

namespace jointkin {

// One subject computed, with the trials its result points into.
struct SubjectWork {
    SubjectResult result;
    MarkerTrial staticTrial;
    std::deque<MarkerTrial> trials;  // stable addresses
    std::string error;
    long frames = 0;
};

/// Computes `spec` with its model (Setup::modelFor). A user error is caught
/// and kept in SubjectWork::error; the result then holds what was done.
/// `reportFrames`: pass frame progress to callbacks.progress.
std::unique_ptr<SubjectWork> computeSubject(const Setup& setup, const SubjectSpec& spec,
                                            const RunCallbacks& callbacks, bool reportFrames);

}  // namespace jointkin
