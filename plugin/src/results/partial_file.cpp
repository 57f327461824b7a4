#include "results/partial_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "jointkin/error.h"

namespace jointkin {

PartialFile::PartialFile(const std::string& path)
    : path_(path), tempPath_(makeTemporaryPath(path)) {
    const std::filesystem::path target(path);
    const std::filesystem::path folder =
        target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
    std::error_code error;
    if (!std::filesystem::is_directory(folder, error))
        throw Error(ErrorContext{path, 0, "", -1},
                    "the output folder '" + folder.string() + "' does not exist");
    file_ = h5::createFile(tempPath_, path_);
}

PartialFile::~PartialFile() {
    if (committed_) return;
    // The file is discarded, and closing it flushes HDF5's metadata: on a
    // full disk that flush fails, and HDF5 1.10 then crashes at exit on the
    // half-closed file. Truncating first gives back the space the run used,
    // so the flush has room; if it fails all the same, the id is left alone.
    if (::truncate(tempPath_.c_str(), 0) != 0) {
        // nothing to do: the file is removed below either way
    }
    h5::closeFileQuietly(file_);
    std::remove(tempPath_.c_str());
}

std::string PartialFile::makeTemporaryPath(const std::string& path) {
    return path + ".partial-" + std::to_string(::getpid());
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
