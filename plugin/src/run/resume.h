// Resuming a run: which subjects an earlier run already finished.
#pragma once

#include <map>
#include <string>

#include "jointkin/run.h"

namespace jointkin {

// SHA-256 of each subject's model text, computed once per model.
class ModelDigests {
  public:
    explicit ModelDigests(const Setup& setup) : setup_(setup) {}
    const std::string& get(const SubjectSpec& subject);

  private:
    const Setup& setup_;
    std::map<const Model*, std::string> digests_;
};

// Subjects already finished by an earlier run with the same model and the
// same input files (by SHA-256): id -> file holding them. Looks in
// setup.outputPath and in the .h5 files of `partsDir`; a file it cannot read
// is warned about and ignored.
std::map<std::string, std::string> findFinishedSubjects(const Setup& setup,
                                                        const std::string& partsDir,
                                                        ModelDigests& modelDigests,
                                                        const RunCallbacks& callbacks);

}  // namespace jointkin
