// The index of a result file (its subjects and their input digests), read to
// resume a run and to merge shards. Layout: docs/hdf5-layout.md.
#include <string>
#include <vector>

#include "jointkin/result_file.h"
#include "results/hdf5_util.h"
#include "results/result_layout.h"

namespace jointkin {
namespace {

// A text attribute of the group `at`; "" if it has none.
std::string readText(const h5::Location& at, const std::string& name) {
    return h5::readTextAttribute(at.id, at, name).value_or("");
}

}  // namespace

ResultFileInfo readResultFileInfo(const std::string& path) {
    const h5::Handle file = openResultFile(path);
    const h5::Location root{file.get(), path, "/"};
    ResultFileInfo info;
    info.angleUnit = readText(root, "angle_unit");
    info.interrupted = readText(root, "interrupted");
    h5::Handle keepProvenance, keepSubjects;
    const h5::Location provenance = h5::openGroup(root, "provenance", keepProvenance);
    info.modelSha256 = readText(provenance, "model_sha256");
    const h5::Location subjects = h5::openGroup(root, "subjects", keepSubjects);
    for (const std::string& id : h5::listLinks(subjects)) {
        h5::Handle keep;
        const h5::Location at = h5::openGroup(subjects, id, keep);
        ResultFileInfo::Subject s;
        s.id = id;
        s.status = readText(at, "status");
        // Layouts up to 1.1 and checksum="sha256" runs: SHA-256; else XXH3.
        s.checksum = h5::hasAttribute(at.id, at, "static_xxh3") ? Checksum::Xxh3 : Checksum::Sha256;
        const std::string kind = toString(s.checksum);
        s.staticDigest = readText(at, "static_" + kind);
        s.modelSha256 = readText(at, "model_sha256");
        s.resumeKey = readText(at, "resume_key");
        if (s.modelSha256.empty()) s.modelSha256 = info.modelSha256;  // layout 1.0
        if (h5::hasLink(at, "trials")) {
            h5::Handle keepTrials;
            const h5::Location trials = h5::openGroup(at, "trials", keepTrials);
            for (const std::string& t : h5::listLinks(trials)) {
                h5::Handle keepTrial;
                const h5::Location trial = h5::openGroup(trials, t, keepTrial);
                s.trialDigests.emplace_back(t, readText(trial, "source_" + kind));
            }
        }
        info.subjects.push_back(std::move(s));
    }
    return info;
}

}  // namespace jointkin
