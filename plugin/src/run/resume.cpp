// Resuming a run: subjects of earlier result files whose model, inputs and
// options are unchanged.
#include "run/resume.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "jointkin/checksum.h"
#include "jointkin/error.h"
#include "jointkin/result_file.h"
#include "jointkin/version.h"
#include "run/subject_pipeline.h"

namespace jointkin {

const std::string& ModelDigests::find(const SubjectSpec& subject) {
    const Model* model = &setup_.modelFor(subject);
    auto it = digests_.find(model);
    if (it == digests_.end()) it = digests_.emplace(model, calcSha256(model->sourceText)).first;
    return it->second;
}

std::string makeResumeKey(const Setup& setup, const SubjectSpec& subject) {
    const ImportSpec spec = makeImportSpec(setup, subject);
    std::ostringstream key;
    key.precision(17);
    key << "program version=" << kVersion << "\n";
    key << "model includes=";
    for (const std::string& file : setup.modelFor(subject).includedFiles) {
        try {
            key << calcFileDigest(file, Checksum::Sha256) << " ";
        } catch (const Error&) {
            key << "unreadable ";  // the model was read, so this is not expected
        }
    }
    key << "\ninput unit=" << (spec.unit ? toString(*spec.unit) : "as each file declares");
    key << "\ninput rate=";
    if (spec.rate_hz)
        key << *spec.rate_hz << " Hz";
    else
        key << "as each file declares";
    key << "\nlab axes=";
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            key << spec.R_LabFile.asMat33()(r, c) << (3 * r + c < 8 ? "," : "");
    key << "\nmarker map=";
    for (const auto& [from, to] : spec.markerMap) key << from << ">" << to << " ";
    key << "\nside=" << toString(subject.side);
    key << "\nsubject parameters=";
    for (const auto& [name, value] : subject.parameters) key << name << "=" << value << " ";
    key << "\ngap fill=" << spec.processing.gapFillMaxFrames << " frames";
    key << "\nlow-pass=" << spec.processing.lowpassCutoff_hz << " Hz, order "
        << spec.processing.lowpassOrder;
    key << "\nangle units=" << toString(setup.angleUnit);
    key << "\nposes=" << (setup.writePoses ? "written" : "left out");
    key << "\ncompression=gzip " << setup.outputGzip;
    key << "\nchecksums=" << toString(setup.checksum) << "\n";
    return key.str();
}

std::string compareResumeKeys(const std::string& earlier, const std::string& now) {
    if (earlier.empty()) return "made by an older jointkin (no resume key)";
    auto split = [](const std::string& key) {
        std::vector<std::pair<std::string, std::string>> lines;
        std::istringstream in(key);
        for (std::string line; std::getline(in, line);) {
            const size_t equals = line.find('=');
            lines.emplace_back(line.substr(0, equals),
                               equals == std::string::npos ? "" : line.substr(equals + 1));
        }
        return lines;
    };
    const auto before = split(earlier), after = split(now);
    std::vector<std::string> changed;
    auto note = [&](const std::string& name) {
        if (std::find(changed.begin(), changed.end(), name) == changed.end())
            changed.push_back(name);
    };
    for (const auto& line : after)
        if (std::find(before.begin(), before.end(), line) == before.end()) note(line.first);
    for (const auto& line : before)
        if (std::find(after.begin(), after.end(), line) == after.end()) note(line.first);
    std::string text;
    for (const std::string& name : changed) text += (text.empty() ? "" : ", ") + name;
    return text.empty() ? "" : text + " changed";
}

FinishedSubjects findFinishedSubjects(const Setup& setup, const std::vector<std::string>& partials,
                                      ModelDigests& modelDigests,
                                      const std::map<std::string, std::string>& keys,
                                      const RunCallbacks& callbacks,
                                      const TrialOpenedAhead* ahead) {
    std::map<std::string, const SubjectSpec*> specs;
    for (const SubjectSpec& s : setup.subjects) specs[s.id] = &s;
    // (path, kind) -> digest, computed once: in the kind the earlier file holds.
    std::map<std::pair<std::string, Checksum>, std::string> digests;
    auto digestOf = [&](const std::string& path, Checksum kind) -> const std::string& {
        auto it = digests.find({path, kind});
        if (it == digests.end()) {
            std::string d;
            try {
                if (ahead && ahead->isFor(path, kind)) d = ahead->digest.get();
                if (d.empty()) d = calcFileDigest(path, kind);  // not begun, or stopped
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
    FinishedSubjects found;
    auto take = [&](const std::string& file) {
        try {
            const ResultFileInfo info = readResultFileInfo(file);
            for (const ResultFileInfo::Subject& s : info.subjects) {
                const auto spec = specs.find(s.id);
                if (s.status != "ok" || spec == specs.end()) continue;
                std::string reason;
                if (s.modelSha256 != modelDigests.find(*spec->second)) {
                    reason = "model changed";
                    if (callbacks.warn)
                        callbacks.warn(file + ": subject '" + s.id +
                                       "' was made with another model and is computed again");
                } else if (!sameInputs(s, *spec->second))
                    reason = "input files changed";
                else
                    reason = compareResumeKeys(s.resumeKey, keys.at(s.id));
                if (reason.empty())
                    found.files[s.id] = file;
                else
                    found.notTaken[s.id] = reason;
            }
        } catch (const Error& e) {
            if (callbacks.warn) callbacks.warn(std::string("ignoring ") + e.what());
        }
    };
    std::error_code error;
    if (std::filesystem::exists(setup.outputPath, error)) take(setup.outputPath);
    for (const std::string& partial : partials) take(partial);
    for (const auto& [id, file] : found.files) found.notTaken.erase(id);
    return found;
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
        // The caller holds the output's lock, so no other run writes this
        // output: every temporary file but ours is stale, whether its pid is
        // gone, reused, or of another host.
        if (digits != std::to_string(::getpid())) stale.push_back((folder / name).string());
    }
    std::sort(stale.begin(), stale.end());
    return stale;
}

}  // namespace jointkin
