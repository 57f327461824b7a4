#include "run/output_guard.h"

#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <vector>

#include "jointkin/error.h"

namespace jointkin {
namespace {

// The files a run reads, each with what it is to the run, for messages.
std::vector<std::pair<std::string, std::string>> listInputs(const Setup& setup) {
    std::vector<std::pair<std::string, std::string>> inputs;
    auto add = [&](const std::string& path, const std::string& role) {
        if (!path.empty()) inputs.emplace_back(path, role);
    };
    add(setup.sourceFile, "setup");
    for (const std::string& file : setup.includedFiles) add(file, "setup's include");
    add(setup.modelFile, "model");
    for (const std::string& file : setup.model.includedFiles) add(file, "model's include");
    for (const SubjectSpec& subject : setup.subjects) {
        const std::string of = " of subject '" + subject.id + "'";
        add(setup.modelFileFor(subject), "model" + of);
        for (const std::string& file : setup.modelFor(subject).includedFiles)
            add(file, "model's include" + of);
        add(subject.staticPath, "static trial" + of);
        for (const TrialSpec& trial : subject.trials)
            add(trial.path, "trial '" + trial.name + "'" + of);
    }
    return inputs;
}

// Refuses a file the run writes that is one of its inputs, however the path
// is spelled ("./a/../b.mat", a symlink, a hard link): same device and inode.
void checkNoInputIs(const Setup& setup, const std::string& written, const std::string& what) {
    struct stat out {};
    if (::stat(written.c_str(), &out) != 0) return;  // a new file is no input
    for (const auto& [input, role] : listInputs(setup)) {
        struct stat in {};
        if (::stat(input.c_str(), &in) == 0 && in.st_dev == out.st_dev && in.st_ino == out.st_ino)
            throw Error(ErrorContext{setup.outputPath, 0, "", -1},
                        what + " is the same file as the " + role + " '" + input +
                            "'; nothing was written: choose another --out or <Output path>");
    }
}

std::filesystem::path findFolder(const std::string& output) {
    const std::filesystem::path path(output);
    return path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
}

// The output folder, made if it is missing.
void makeOutputFolder(const std::string& output) {
    const std::filesystem::path folder = findFolder(output);
    std::error_code error;
    if (std::filesystem::is_directory(folder, error)) return;
    std::filesystem::create_directories(folder, error);
    if (error || !std::filesystem::is_directory(folder, error))
        throw Error(ErrorContext{output, 0, "", -1},
                    "cannot create the output folder '" + folder.string() +
                        "': " + (error ? error.message() : "it is not a folder") +
                        "; choose an output in a folder you can write");
}

void checkNameLengths(const std::string& output, const std::string& longest) {
    const std::filesystem::path folder = findFolder(output);
    const long asked = ::pathconf(folder.c_str(), _PC_NAME_MAX);  // -1: the folder is not made yet
    const long nameMax = asked > 0 ? asked : NAME_MAX;
    const size_t name = std::filesystem::path(longest).filename().string().size();
    if (name > static_cast<size_t>(nameMax))
        throw Error(ErrorContext{output, 0, "", -1},
                    "the file name is too long: with its temporary suffix it is " +
                        std::to_string(name) + " characters ('" +
                        std::filesystem::path(longest).filename().string().substr(0, 40) +
                        "...'), and the file system allows " + std::to_string(nameMax) +
                        "; choose a shorter output name");
    const std::string absolute = std::filesystem::absolute(longest).string();
    if (absolute.size() >= PATH_MAX)
        throw Error(ErrorContext{output, 0, "", -1},
                    "the output path is too long: " + std::to_string(absolute.size()) +
                        " characters with its temporary suffix, the system allows " +
                        std::to_string(PATH_MAX - 1) + "; choose a shorter path");
}

void checkWritable(const Setup& setup) {
    const std::string& output = setup.outputPath;
    const std::filesystem::path folder = findFolder(output);
    struct statvfs fs {};
    const bool known = ::statvfs(folder.c_str(), &fs) == 0;
    if ((known && (fs.f_flag & ST_RDONLY)) ||
        (::access(folder.c_str(), W_OK | X_OK) != 0 && errno == EROFS))
        throw Error(ErrorContext{output, 0, "", -1},
                    "the output folder '" + folder.string() +
                        "' is on a read-only file system; choose an output elsewhere");
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw Error(ErrorContext{output, 0, "", -1},
                    "cannot write in the output folder '" + folder.string() +
                        "': " + std::strerror(errno) +
                        "; choose an output in a folder you can write, or change its permissions");
    if (!known) return;  // free space cannot be estimated here
    std::uint64_t needed =
        kMinimumFreeBytes + setup.sourceText.size() + setup.model.sourceText.size();
    for (const SubjectSpec& subject : setup.subjects)
        if (subject.model) needed += subject.model->model.sourceText.size();
    const std::uint64_t free = static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
    if (free < needed)
        throw Error(ErrorContext{output, 0, "", -1},
                    "only " + std::to_string(free / 1024) +
                        " KiB are free on the file system of '" + folder.string() +
                        "', and the result file needs at least " + std::to_string(needed / 1024) +
                        " KiB; free some space or choose an output elsewhere");
}

}  // namespace

void checkOutputPlace(const Setup& setup, const std::string& tempPath,
                      const std::string& lockPath) {
    const std::string& output = setup.outputPath;
    const ErrorContext where{output, 0, "", -1};
    if (output.empty()) throw Error("no output file: give --out or <Output path>");
    checkNameLengths(output, tempPath.size() > lockPath.size() ? tempPath : lockPath);
    struct stat status {};
    if (::stat(output.c_str(), &status) == 0 && S_ISDIR(status.st_mode))
        throw Error(where, "the output is a folder; give a file in it, such as '" +
                               (std::filesystem::path(output) / "results.h5").string() + "'");
    checkNoInputIs(setup, output, "the output");
    checkNoInputIs(setup, tempPath, "the output's temporary file '" + tempPath + "'");
    checkNoInputIs(setup, lockPath, "the output's lock file '" + lockPath + "'");
    makeOutputFolder(output);
    checkWritable(setup);
}

}  // namespace jointkin
