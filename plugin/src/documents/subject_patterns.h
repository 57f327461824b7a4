// Finding subjects on disk by path patterns (private).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/setup.h"

namespace jointkin {

class Element;

/// The subjects of a <SubjectPattern> element `at`, found by walking the
/// folders: every file matching `staticPattern` (a path with {subject} and
/// {trial} fields) is a subject whose trials are the files matching
/// `trialPattern` with that subject, in sorted order. Throws Error (at `static` or `trials`) for a
/// pattern without {subject}, an unknown field, or a subject without trials.
/// A trial is named by its {trial} field, or by its file stem when the
/// pattern has none.
std::vector<SubjectSpec> discoverPatternSubjects(const std::string& staticPattern,
                                                 const std::string& trialPattern,
                                                 const Element& at);

/// The name discoverPatternSubjects() gives the trial file `path` of subject
/// `subjectId` under `trialPattern`, or nullopt when the pattern does not
/// match the path; so a <Subject> that lists a file the pattern also finds
/// names it the same way. Throws Error (at `where`) for a bad pattern.
std::optional<std::string> findPatternTrialName(const std::string& trialPattern,
                                                const std::string& subjectId,
                                                const std::string& path, const ErrorContext& where);

}  // namespace jointkin
