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
// Call it holding the output's lock (OutputLock): then every such file but
// this process's is stale.
std::vector<std::string> findStalePartials(const std::string& output);

// Everything besides the model text and the input files that decides a
// subject's numbers or what the file holds of it, one "name=value" line
// each, names as a user knows them ("angle units=deg"): the program
// version, the digests of the model's includes, the input unit, lab axes,
// marker map, side, gap fill, low-pass, angle units, poses, compression and
// checksums. Written as the subject's resume_key; a subject is resumed only
// when it is equal.
std::string makeResumeKey(const Setup& setup, const SubjectSpec& subject);

// Why an earlier subject is not taken: "angle units, poses changed" (the
// names of the lines of two resume keys that differ), or "made by an older
// jointkin" for a subject without a key. "" when they are equal.
std::string compareResumeKeys(const std::string& earlier, const std::string& now);

// Subjects of an earlier run to take instead of computing them.
struct FinishedSubjects {
    std::map<std::string, std::string> files;  ///< id -> the file holding it
    /// id -> why a subject an earlier run finished is computed again: "model
    /// changed", "input files changed", or compareResumeKeys().
    std::map<std::string, std::string> notTaken;
};

// Subjects already finished by an earlier run with the same model, the same
// input files (by their digests) and the same resume key. Looks in
// setup.outputPath and in `partials` (findStalePartials: subjects there are
// taken only where their status says "ok", which is written after their data
// are on disk); a file it cannot read is warned about and ignored. `keys`:
// makeResumeKey() of each subject of the setup, by id. The digest of
// `ahead`'s trial, begun by the caller, is waited for instead of computed
// again.
FinishedSubjects findFinishedSubjects(const Setup& setup, const std::vector<std::string>& partials,
                                      ModelDigests& modelDigests,
                                      const std::map<std::string, std::string>& keys,
                                      const RunCallbacks& callbacks,
                                      const TrialOpenedAhead* ahead = nullptr);

}  // namespace jointkin
