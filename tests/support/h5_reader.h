// Independent reading of result files with the HDF5 C API, for tests: every
// reader checks the stored type as well as the values (ADD_FAILURE on a
// mismatch), so a test never reads its answer through jointkin's own writer.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

namespace jointkin::test {

/// An HDF5 identifier closed on destruction.
class H5Id {
  public:
    using Closer = herr_t (*)(hid_t);
    H5Id(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    ~H5Id() {
        if (id_ >= 0) closer_(id_);
    }
    H5Id(H5Id&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
    H5Id(const H5Id&) = delete;
    H5Id& operator=(const H5Id&) = delete;
    H5Id& operator=(H5Id&&) = delete;
    hid_t get() const { return id_; }
    bool isValid() const { return id_ >= 0; }

  private:
    hid_t id_;
    Closer closer_;
};

/// Opens read-only (HDF5's own error printing off); a test failure if it cannot.
H5Id openFile(const std::string& path);
/// True when the link `path` exists (its parent groups must exist).
bool hasLink(hid_t file, const std::string& path);
std::vector<hsize_t> readShape(hid_t file, const std::string& path);
/// A float64 dataset's values in storage order.
std::vector<double> readDoubles(hid_t file, const std::string& path);
/// A uint8 dataset's values.
std::vector<unsigned char> readBytes(hid_t file, const std::string& path);
H5Id openAttribute(hid_t file, const std::string& object, const std::string& name);
/// Variable-length UTF-8 strings (the layout's only string kind).
std::vector<std::string> readStringsAttribute(hid_t file, const std::string& object,
                                              const std::string& name);
/// A single-string attribute.
std::string readStringAttribute(hid_t file, const std::string& object, const std::string& name);
std::string readStringDataset(hid_t file, const std::string& path);
std::vector<double> readDoublesAttribute(hid_t file, const std::string& object,
                                         const std::string& name);
/// Integer attribute values; also checks they are stored as 32-bit integers.
std::vector<int> readIntsAttribute(hid_t file, const std::string& object, const std::string& name);

}  // namespace jointkin::test
