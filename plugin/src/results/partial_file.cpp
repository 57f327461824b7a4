#include "results/partial_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "jointkin/error.h"

namespace jointkin {

PartialFile::PartialFile(const std::string& path)
    : path_(path), tempPath_(path + ".partial-" + std::to_string(::getpid())) {
    const std::filesystem::path target(path);
    const std::filesystem::path folder =
        target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(folder))
        throw Error(ErrorContext{path, 0, "", -1},
                    "the output folder '" + folder.string() + "' does not exist");
    file_ = h5::createFile(tempPath_, path_);
}

PartialFile::~PartialFile() {
    if (committed_) return;
    file_.reset();
    std::remove(tempPath_.c_str());
}

std::string PartialFile::abandon() {
    h5::flushFile(getRoot());
    file_.reset();
    committed_ = true;  // kept, not removed
    return tempPath_;
}

void PartialFile::commit() {
    h5::flushFile(getRoot());
    file_.reset();
    std::error_code error;
    std::filesystem::rename(tempPath_, path_, error);
    if (error)
        throw Error(ErrorContext{path_, 0, "", -1},
                    "cannot move the finished file into place: " + error.message());
    committed_ = true;
}

}  // namespace jointkin
