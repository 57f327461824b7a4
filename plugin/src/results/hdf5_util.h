// Thin checked wrappers over the HDF5 C API (private to the library): every
// call is checked once, failures throw Error with the object path and HDF5's
// own message, and ids live in RAII handles. Writing first, then reading.
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace jointkin::h5 {

/// Owns an HDF5 id and closes it with the matching H5*close.
class Handle {
  public:
    using Closer = herr_t (*)(hid_t);
    Handle() = default;
    Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    ~Handle() { reset(); }
    Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
    Handle& operator=(Handle&& other) noexcept;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    hid_t get() const { return id_; }
    void reset();
    /// Gives up ownership: the id is no longer closed by this handle.
    hid_t release();

  private:
    hid_t id_ = -1;
    Closer closer_ = nullptr;
};

/// Throws Error naming `file`, `path` and `what` with HDF5's error stack text.
[[noreturn]] void throwError(const std::string& file, const std::string& path,
                             const std::string& what);

/// A location (file or group) with its path for messages.
struct Location {
    hid_t id;
    std::string file;
    std::string path;
};

/// Creates (truncates) the file `path`; `file` names it in messages (e.g. the
/// final name of a temporary file). HDF5's own error printing is turned off.
Handle createFile(const std::string& path, const std::string& file);
/// Flushes the whole file `at` (any location in it) to disk.
void flushFile(const Location& at);
/// Closes a file that is being discarded, without an error: if HDF5 cannot
/// close it (its last flush failed), the id is given up, never closed twice.
void closeFileQuietly(Handle& file);

Handle createGroup(const Location& parent, const std::string& name);
/// Group at `parent/name`, creating intermediate groups as needed.
Location makeChild(const Location& parent, const std::string& name, Handle& keep);

/// Copies the object `fromName` of `from` (a group with all it holds, or a
/// dataset) to `toName` in `to`, creating intermediate groups. Names may be
/// absolute paths.
void copyObject(const Location& from, const std::string& fromName, const Location& to,
                const std::string& toName);

/// Writes a float64 dataset of shape `dims` (row-major data).
void writeDoubles(const Location& at, const std::string& name, const std::vector<hsize_t>& dims,
                  const double* data, Handle* dataset = nullptr);

/// A dataset written row block by row block: shape {rows, rest...} of float64
/// or uint8. Uncompressed (gzip 0) it is contiguous, allocated when created,
/// and each block's rows are written to their place in the file with pwrite
/// (no HDF5 call, no chunk index). With gzip 1-9 it is chunked by
/// `chunkRows` rows (the last chunk may be partial) and HDF5's filter
/// pipeline (shuffle, deflate) writes the rows.
class RowWriter {
  public:
    RowWriter() = default;
    /// Creates `name` in `at`. `type` is H5T_IEEE_F64LE or H5T_STD_U8LE.
    /// `directFd`: findDirectDescriptor() of the file, found once per file
    /// (-1: every row is written through HDF5).
    RowWriter(const Location& at, const std::string& name, hid_t type,
              const std::vector<hsize_t>& dims, hsize_t chunkRows, int gzip, int directFd);
    /// Writes rows [row, row + rows) from `data` (row-major, native type).
    /// Compressed, `row` should start a chunk and `rows` fill it (or end the
    /// dataset), or HDF5 reads the chunk back to merge them.
    /// An uncompressed dataset is contiguous, its space allocated when it is
    /// created, and its rows go straight to the file with pwrite: no HDF5
    /// call, so no lock is needed (isLockFree()). A compressed one goes
    /// through HDF5 and must be written under the writer's lock.
    void write(hsize_t row, hsize_t rows, const void* data);
    bool isLockFree() const { return fd_ >= 0; }
    hid_t get() const { return set_.get(); }

  private:
    Location at_;
    std::string name_;
    Handle set_;
    hid_t memoryType_ = -1;
    std::vector<hsize_t> dims_;
    std::size_t rowBytes_ = 0;
    int fd_ = -1;               // the file's descriptor, for a contiguous dataset
    std::uint64_t offset_ = 0;  // where its values start in the file
};

/// The descriptor of `file` when HDF5 writes it with its sec2 driver (as
/// createFile() makes it), for RowWriter to write rows beside HDF5; else -1.
int findDirectDescriptor(hid_t file);

/// Writes a uint8 dataset of length n, chunked and deflated when large.
void writeBytes(const Location& at, const std::string& name, hsize_t n, const unsigned char* data,
                Handle* dataset = nullptr);
/// A scalar variable-length UTF-8 string dataset.
void writeStringDataset(const Location& at, const std::string& name, const std::string& text,
                        Handle* dataset = nullptr);

void writeAttribute(hid_t object, const Location& at, const std::string& name,
                    const std::string& value);
void writeAttribute(hid_t object, const Location& at, const std::string& name,
                    const std::vector<std::string>& values);
void writeAttribute(hid_t object, const Location& at, const std::string& name, double value);
void writeAttribute(hid_t object, const Location& at, const std::string& name,
                    const std::vector<double>& values);
void writeAttribute(hid_t object, const Location& at, const std::string& name, long value);
void writeAttribute(hid_t object, const Location& at, const std::string& name,
                    const std::vector<long>& values);

// Reading.

/// Opens `path` read-only; Error naming it if it is not an HDF5 file. HDF5's
/// own error printing is turned off.
Handle openFile(const std::string& path);
/// The group `name` under `parent` (a relative or absolute path); Error if
/// it is missing or not a group.
Location openGroup(const Location& parent, const std::string& name, Handle& keep);
/// Whether the link `name` (a relative or absolute path whose parent groups
/// exist) is in `at`.
bool hasLink(const Location& at, const std::string& name);
/// Removes the link `name` from `at` (a subject begun and given up).
void deleteLink(const Location& at, const std::string& name);
/// Removes the attribute `name` of `object` (at `at`) so it can be written anew.
void deleteAttribute(hid_t object, const Location& at, const std::string& name);
/// The names of the links in the group `at`, in name order.
std::vector<std::string> listLinks(const Location& at);

bool hasAttribute(hid_t object, const Location& at, const std::string& name);
/// A text attribute of `object` (at `at`); nullopt if there is none, Error
/// if it is not text.
std::optional<std::string> readTextAttribute(hid_t object, const Location& at,
                                             const std::string& name);
/// A scalar integer attribute; nullopt if there is none, Error if it is not
/// a number.
std::optional<long> readIntAttribute(hid_t object, const Location& at, const std::string& name);

}  // namespace jointkin::h5
