// An HDF5 file written under a temporary sibling name and renamed into place
// only when complete, so a failed run never leaves a file that looks
// complete. Used by the result writer and by the merge.
#pragma once

#include <string>

#include "results/hdf5_util.h"

namespace jointkin {

class PartialFile {
  public:
    /// Creates makeTemporaryPath(path). Throws Error naming `path` if its folder
    /// does not exist or the file cannot be created.
    explicit PartialFile(const std::string& path);
    /// Without commit(): closes and removes the temporary file.
    ~PartialFile();
    PartialFile(const PartialFile&) = delete;
    PartialFile& operator=(const PartialFile&) = delete;

    /// The file's root group; messages name the final path.
    h5::Location getRoot() const { return {file_.get(), path_, "/"}; }
    /// Flushes and closes the file and renames it to the final path. Every
    /// group or dataset opened in it must be closed first.
    void commit();
    /// `path.partial-<pid>` of this process: the temporary name.
    static std::string makeTemporaryPath(const std::string& path);

  private:
    std::string path_, tempPath_;
    h5::Handle file_;
    bool committed_ = false;
};

}  // namespace jointkin
