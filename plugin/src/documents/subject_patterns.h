// Finding subjects on disk by path patterns (private).
#pragma once

#include <string>
#include <vector>

#include "jointkin/setup.h"

namespace jointkin {

class Element;

/// The subjects of a <SubjectPattern> element `at`, found by walking the
/// folders: every file matching `staticPattern` (a path with {subject} and
/// {trial} fields) is a subject whose trials are the files matching
/// `trialPattern` with that subject, in sorted order. Throws Error (at `static` or `trials`) for a
/// pattern without {subject}, an unknown field, or a subject without trials.
std::vector<SubjectSpec> discoverPatternSubjects(const std::string& staticPattern,
                                                 const std::string& trialPattern,
                                                 const Element& at);

}  // namespace jointkin
