// Resuming a run: which subjects an earlier run already finished.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "jointkin/run.h"

namespace jointkin {

// SHA-256 of each subject's model text, computed once per model (find: cheap after the first).
class ModelDigests {
  public:
    explicit ModelDigests(const Setup& setup) : setup_(setup) {}
    /// The digest of the subject's model, computed the first time it is asked for.
    const std::string& find(const SubjectSpec& subject);

  private:
    const Setup& setup_;
    std::map<const Model*, std::string> digests_;
};

// The temporary files `output.partial-<pid>` of runs that are no longer
// running (killed, or stopped by a crash): what a resume can take from.
std::vector<std::string> findStalePartials(const std::string& output);

// Subjects already finished by an earlier run with the same model and the
// same input files (by SHA-256): id -> file holding them. Looks in
// setup.outputPath and in `partials` (findStalePartials: subjects there are
// taken only where their status says "ok", which is written after their data
// are on disk); a file it cannot read is warned about and ignored.
std::map<std::string, std::string> findFinishedSubjects(const Setup& setup,
                                                        const std::vector<std::string>& partials,
                                                        ModelDigests& modelDigests,
                                                        const RunCallbacks& callbacks);

}  // namespace jointkin
