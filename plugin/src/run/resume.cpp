// Resuming a run: subjects of earlier result files whose model and inputs
// are unchanged.
#include "run/resume.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include <filesystem>

#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "jointkin/result_file.h"

namespace jointkin {

const std::string& ModelDigests::find(const SubjectSpec& subject) {
    const Model* model = &setup_.modelFor(subject);
    auto it = digests_.find(model);
    if (it == digests_.end()) it = digests_.emplace(model, calcSha256(model->sourceText)).first;
    return it->second;
}

std::map<std::string, std::string> findFinishedSubjects(const Setup& setup,
                                                        const std::vector<std::string>& partials,
                                                        ModelDigests& modelDigests,
                                                        const RunCallbacks& callbacks) {
    std::map<std::string, const SubjectSpec*> specs;
    for (const SubjectSpec& s : setup.subjects) specs[s.id] = &s;
    // (path, kind) -> digest, computed once: in the kind the earlier file holds.
    std::map<std::pair<std::string, Checksum>, std::string> digests;
    auto digestOf = [&](const std::string& path, Checksum kind) -> const std::string& {
        auto it = digests.find({path, kind});
        if (it == digests.end()) {
            std::string d;
            try {
                d = calcFileDigest(path, kind);
            } catch (const Error&) {
            }
            it = digests.emplace(std::make_pair(path, kind), d).first;
        }
        return it->second;
    };
    auto sameInputs = [&](const ResultFileInfo::Subject& done, const SubjectSpec& spec) {
        if (done.staticDigest.empty() ||
            done.staticDigest != digestOf(spec.staticPath, done.checksum))
            return false;
        if (done.trialDigests.size() != spec.trials.size()) return false;
        for (const TrialSpec& t : spec.trials) {
            bool match = false;
            for (const auto& [name, digest] : done.trialDigests)
                match = match || (name == t.name && digest == digestOf(t.path, done.checksum));
            if (!match) return false;
        }
        return true;
    };
    std::map<std::string, std::string> finished;
    auto take = [&](const std::string& file) {
        try {
            const ResultFileInfo info = readResultFileInfo(file);
            for (const ResultFileInfo::Subject& s : info.subjects) {
                const auto spec = specs.find(s.id);
                if (s.status != "ok" || spec == specs.end()) continue;
                if (s.modelSha256 != modelDigests.find(*spec->second)) {
                    if (callbacks.warn)
                        callbacks.warn(file + ": subject '" + s.id +
                                       "' was made with another model and is computed again");
                    continue;
                }
                if (sameInputs(s, *spec->second)) finished[s.id] = file;
            }
        } catch (const Error& e) {
            if (callbacks.warn) callbacks.warn(std::string("ignoring ") + e.what());
        }
    };
    if (std::filesystem::exists(setup.outputPath)) take(setup.outputPath);
    for (const std::string& partial : partials) take(partial);
    return finished;
}

std::vector<std::string> findStalePartials(const std::string& output) {
    const std::filesystem::path path(output);
    const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
    const std::string prefix = path.filename().string() + ".partial-";
    std::vector<std::string> stale;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
        const std::string name = entry.path().filename().string();
        if (name.compare(0, prefix.size(), prefix) != 0) continue;
        const std::string digits = name.substr(prefix.size());
        if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
        const long pid = std::stol(digits);
        if (pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
            stale.push_back((folder / name).string());
    }
    std::sort(stale.begin(), stale.end());
    return stale;
}

}  // namespace jointkin
