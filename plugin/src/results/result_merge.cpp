// Result files of one model (e.g. the shards of a run) merged into one of the
// same layout (docs/hdf5-layout.md).
#include <sys/stat.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/result_file.h"
#include "results/hdf5_util.h"
#include "results/partial_file.h"
#include "results/result_layout.h"
#include "support/output_lock.h"

namespace jointkin {
namespace {

// Copies the model of a subject (SHA-256 `sha`) from `src` into the merged
// file `out`, unless it is there already. A layout 1.0 source has only
// /provenance/model_xml, its one model.
void copyModel(const h5::Location& src, const std::string& sha, const h5::Location& out) {
    const std::string at = "/provenance/models/" + sha;
    const bool present = h5::hasLink(out, "/provenance/models") && h5::hasLink(out, at);
    if (sha.empty() || present) return;
    const bool layout10 = !h5::hasLink(src, "/provenance/models");
    h5::copyObject(src, layout10 ? "/provenance/model_xml" : at, out, at);
}

// Checks that every source shares the angle unit of the first and that no
// subject is listed twice. Returns the index of each source file.
std::map<std::string, ResultFileInfo> readSourceInfos(const std::vector<SubjectSource>& subjects,
                                                      const std::string& firstFile) {
    std::map<std::string, ResultFileInfo> infos;
    for (const SubjectSource& s : subjects)
        if (!s.file.empty() && !infos.count(s.file)) infos[s.file] = readResultFileInfo(s.file);
    const ResultFileInfo& first = infos[firstFile];
    std::map<std::string, std::string> seen;
    for (const SubjectSource& s : subjects) {
        const std::string where = s.file.empty() ? "the subjects missing" : s.file;
        if (const auto it = seen.find(s.id); it != seen.end())
            throw Error(ErrorContext{where, 0, "subject '" + s.id + "'", -1},
                        "also in " + it->second);
        seen[s.id] = where;
        if (s.file.empty()) continue;
        const ResultFileInfo& info = infos[s.file];
        if (info.angleUnit != first.angleUnit)
            throw Error(
                ErrorContext{s.file, 0, "/", -1},
                "angles in " + info.angleUnit + ", but " + firstFile + " has " + first.angleUnit);
    }
    return infos;
}

// Copies subject `id` of `src` (described by `info`) under `subjectsAt`, with
// its model text into the merged file's /provenance/models.
void copySubject(const h5::Location& src, const ResultFileInfo& info, const std::string& id,
                 const h5::Location& subjectsAt, const h5::Location& root) {
    h5::copyObject(src, "/subjects/" + id, subjectsAt, id);
    for (const ResultFileInfo::Subject& subject : info.subjects) {
        if (subject.id != id || subject.status != "ok") continue;
        copyModel(src, subject.modelSha256, root);
        // A layout 1.0 subject names no model; in the merged file the first
        // source's /provenance would then speak for it.
        h5::Handle keepGroup;
        const h5::Location at = h5::openGroup(subjectsAt, id, keepGroup);
        if (h5::hasAttribute(at.id, at, "model_sha256")) continue;
        h5::writeAttribute(at.id, at, "model_sha256", subject.modelSha256);
        h5::Handle keepProvenance;
        const h5::Location provenance = h5::openGroup(src, "provenance", keepProvenance);
        h5::writeAttribute(
            at.id, at, "model_file",
            h5::readTextAttribute(provenance.id, provenance, "model_file").value_or(""));
    }
}

}  // namespace

void mergeResultFiles(const std::vector<SubjectSource>& subjects, const std::string& output,
                      const std::string& commandLine) {
    const auto withFile = std::find_if(subjects.begin(), subjects.end(),
                                       [](const SubjectSource& s) { return !s.file.empty(); });
    if (withFile == subjects.end())
        throw Error(ErrorContext{output, 0, "", -1}, "nothing to merge");
    const std::string& firstFile = withFile->file;
    const std::map<std::string, ResultFileInfo> infos = readSourceInfos(subjects, firstFile);
    // An input is never replaced, however its path is spelled (a symlink,
    // "./a/../b.h5", a hard link): same device and inode.
    struct stat written {};
    if (::stat(output.c_str(), &written) == 0)
        for (const auto& [file, info] : infos) {
            struct stat in {};
            if (::stat(file.c_str(), &in) == 0 && in.st_dev == written.st_dev &&
                in.st_ino == written.st_ino)
                throw Error(ErrorContext{output, 0, "", -1},
                            "the merged file is the same file as the input '" + file +
                                "'; nothing was written: choose another --out");
        }
    const OutputLock lock(output);
    PartialFile out(output);
    const h5::Location root = out.getRoot();
    writeRootAttributes(root, infos.at(firstFile).angleUnit);
    std::vector<std::string> sources;
    for (const auto& [file, info] : infos) sources.push_back(file);
    h5::writeAttribute(root.id, root, "merged_from", sources);
    h5::writeAttribute(root.id, root, "merge_command_line", commandLine);
    // A merge of an interrupted run's file is as incomplete as that file.
    for (const auto& [file, info] : infos)
        if (!info.interrupted.empty()) {
            h5::writeAttribute(root.id, root, "interrupted", info.interrupted);
            break;
        }
    {
        const h5::Handle file = openResultFile(firstFile);
        h5::copyObject({file.get(), firstFile, "/"}, "/provenance", root, "/provenance");
    }
    {
        h5::Handle keep;  // closed before the commit
        const h5::Location subjectsAt = h5::makeChild(root, "subjects", keep);
        for (const SubjectSource& s : subjects) {
            if (!s.file.empty()) {
                // The source opened for each subject: HDF5 holds on to about
                // 0.3 MB for every subject copied out of a file kept open
                // (1,000 subjects: 320 MB instead of 50 MB); opening is cheap.
                const h5::Handle file = openResultFile(s.file);
                copySubject({file.get(), s.file, "/"}, infos.at(s.file), s.id, subjectsAt, root);
                continue;
            }
            h5::Handle keepGroup;
            const h5::Location at = h5::makeChild(subjectsAt, s.id, keepGroup);
            h5::writeAttribute(at.id, at, "status", std::string("failed"));
            h5::writeAttribute(at.id, at, "error", s.missing);
        }
    }
    out.commit();
}

}  // namespace jointkin
