#include "results/hdf5_util.h"

#include <algorithm>
#include <cstring>

#include "jointkin/error.h"
#include "support/file_io.h"

namespace jointkin::h5 {
namespace {

// HDF5 closes every open id at exit; a file whose close failed (a full disk)
// makes that crash in 1.10. Every id of ours is closed by its Handle, so the
// exit handler has nothing to do: it is not installed. (Effective only
// before the first HDF5 call, which is why it runs as the library loads.)
[[maybe_unused]] const bool kNoExitHandler = H5dont_atexit() >= 0;

herr_t collectMessage(unsigned n, const H5E_error2_t* e, void* data) {
    auto* text = static_cast<std::string*>(data);
    if (n > 0) *text += "; ";
    *text += e->desc ? e->desc : "";
    if (e->func_name) *text += std::string(" (") + e->func_name + ")";
    return 0;
}

std::string join(const Location& at, const std::string& name) {
    if (!name.empty() && name[0] == '/') return name;
    return at.path == "/" ? "/" + name : at.path + "/" + name;
}

void check(herr_t status, const Location& at, const std::string& name, const char* what) {
    if (status < 0) throwError(at.file, join(at, name), what);
}

hid_t checkId(hid_t id, const Location& at, const std::string& name, const char* what) {
    if (id < 0) throwError(at.file, join(at, name), what);
    return id;
}

Handle makeStringType() {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    return type;
}

// The string type and the scalar dataspace every attribute and string
// dataset is written with, made once per process and shared: making and
// closing them for each attribute was most of its HDF5 calls (a subject has
// about 100 attributes). HDF5 ids are global to the process; these are never
// closed, and go with it.
hid_t getStringType() {
    static const hid_t type = makeStringType().release();
    return type;
}

hid_t getScalarSpace() {
    static const hid_t space = H5Screate(H5S_SCALAR);
    return space;
}

void writeAttributeRaw(hid_t object, const Location& at, const std::string& name, hid_t type,
                       hid_t space, const void* data) {
    Handle attr(checkId(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), at,
                        name, "cannot create attribute"),
                H5Aclose);
    check(H5Awrite(attr.get(), type, data), at, name, "cannot write attribute");
}

// Link creation properties that create missing intermediate groups.
Handle makeIntermediateGroupsLcpl() {
    Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
    H5Pset_create_intermediate_group(lcpl.get(), 1);
    return lcpl;
}

Handle makeSpace(const std::vector<hsize_t>& dims) {
    return Handle(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
}

// A dataset written whole of at most this many bytes is compact: its values
// live in its object header, with no block of their own to allocate and
// write (a subject's calibration poses, static posture, landmarks).
constexpr size_t kCompactBytes = 8 * 1024;

// Creation properties of every dataset: without the times of creation and
// of each change in its object header (HDF5 keeps them unless told not to).
// They told nothing the file's `created_utc` does not, and keeping them up to
// date cost 2-3% of a 100-subject batch (docs/data-path.md).
Handle makeDcpl() {
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_obj_track_times(dcpl.get(), 0);
    return dcpl;
}

// Every H5Dwrite of the writer goes through this transfer list. Where a
// write converts (a string from memory to the file's variable-length form),
// HDF5 allocates and zeroes a conversion buffer of the list's size, by
// default 1 MiB for a single string. On a machine where memory touched for
// the first time costs 5-12 us a page (December 2026), the six such writes of a result file
// took 8 ms; 64 KiB holds any one element the writer converts.
hid_t getWriteDxpl() {
    static const hid_t dxpl = [] {
        const hid_t id = H5Pcreate(H5P_DATASET_XFER);
        H5Pset_buffer(id, 64 << 10, nullptr, nullptr);
        return id;
    }();
    return dxpl;
}

// The same for groups, made once per process (see getStringType()).
hid_t getGcpl() {
    static const hid_t gcpl = [] {
        const hid_t id = H5Pcreate(H5P_GROUP_CREATE);
        H5Pset_obj_track_times(id, 0);
        return id;
    }();
    return gcpl;
}

// Creation properties of a dataset written whole: compact when it is small.
Handle makeWholeDatasetDcpl(size_t bytes) {
    Handle dcpl = makeDcpl();
    if (bytes <= kCompactBytes) H5Pset_layout(dcpl.get(), H5D_COMPACT);
    return dcpl;
}

// Creation properties of an uncompressed per-frame dataset: contiguous, its
// whole space allocated now and never filled (every row is written once).
// The same for every such dataset, so made once, like getGcpl().
hid_t getDirectDcpl() {
    static const hid_t dcpl = [] {
        const hid_t id = H5Pcreate(H5P_DATASET_CREATE);
        H5Pset_obj_track_times(id, 0);
        H5Pset_layout(id, H5D_CONTIGUOUS);
        H5Pset_alloc_time(id, H5D_ALLOC_TIME_EARLY);
        H5Pset_fill_time(id, H5D_FILL_TIME_NEVER);
        return id;
    }();
    return dcpl;
}

// File access of the writer: a metadata cache of a fixed kMetadataCacheBytes.
// A run flushes the file after every subject (the status "ok" must follow
// its data to disk), and HDF5 1.10's flush walks every entry in the cache,
// so its cost grows with the cache: with the default cache (2 MB, growing to
// 32 MB) the flushes of a 100-subject batch took 10-12% of the run, with
// 256 KB under 1% (perf, docs/data-path.md). The writer only adds objects:
// an evicted one is written once and seldom read again, so a small cache
// costs few extra reads. 64 KB against 256 KB, alternating runs: the
// 100-subject batch 346 -> 314 ms (--jobs 1), 324 -> 310 ms (--jobs 2), with
// poses 393 -> 362 ms; 32 KB was slower (350 against 313 ms), a 1 M-frame
// trial the same.
constexpr size_t kMetadataCacheBytes = 64 * 1024;

Handle makeWriterAccess(const std::string& file) {
    Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5AC_cache_config_t config;
    config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    H5Pget_mdc_config(access.get(), &config);
    config.set_initial_size = true;
    config.initial_size = config.min_size = config.max_size = kMetadataCacheBytes;
    config.incr_mode = H5C_incr__off;
    config.flash_incr_mode = H5C_flash_incr__off;
    config.decr_mode = H5C_decr__off;
    if (H5Pset_mdc_config(access.get(), &config) < 0)
        throwError(file, "/", "cannot set up the metadata cache");
    return access;
}

}  // namespace

Handle& Handle::operator=(Handle&& other) noexcept {
    if (this != &other) {
        reset();
        id_ = other.id_;
        closer_ = other.closer_;
        other.id_ = -1;
    }
    return *this;
}

hid_t Handle::release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
}

void Handle::reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = -1;
}

void throwError(const std::string& file, const std::string& path, const std::string& what) {
    std::string detail;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collectMessage, &detail);
    H5Eclear2(H5E_DEFAULT);
    throw Error(ErrorContext{file, 0, path, -1},
                what + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
}

Handle createFile(const std::string& path, const std::string& file) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported through Error
    const Handle access = makeWriterAccess(file);
    const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get());
    if (id < 0) throwError(file, "/", "cannot create the output file " + path);
    return Handle(id, H5Fclose);
}

void flushFile(const Location& at) {
    if (H5Fflush(at.id, H5F_SCOPE_GLOBAL) < 0) throwError(at.file, "/", "cannot flush the file");
}

void closeFileQuietly(Handle& file) {
    const hid_t id = file.release();
    if (id >= 0 && H5Fclose(id) < 0) H5Eclear2(H5E_DEFAULT);
}

Handle createGroup(const Location& parent, const std::string& name) {
    const Handle lcpl = makeIntermediateGroupsLcpl();
    return Handle(checkId(H5Gcreate2(parent.id, name.c_str(), lcpl.get(), getGcpl(), H5P_DEFAULT),
                          parent, name, "cannot create group"),
                  H5Gclose);
}

Location makeChild(const Location& parent, const std::string& name, Handle& keep) {
    keep = createGroup(parent, name);
    return Location{keep.get(), parent.file, join(parent, name)};
}

void copyObject(const Location& from, const std::string& fromName, const Location& to,
                const std::string& toName) {
    const Handle lcpl = makeIntermediateGroupsLcpl();
    check(H5Ocopy(from.id, fromName.c_str(), to.id, toName.c_str(), H5P_DEFAULT, lcpl.get()), to,
          toName, ("cannot copy from " + from.file).c_str());
}

void writeDoubles(const Location& at, const std::string& name, const std::vector<hsize_t>& dims,
                  const double* data, Handle* dataset) {
    Handle space = makeSpace(dims);
    size_t count = 1;
    for (hsize_t d : dims) count *= d;
    const Handle dcpl = makeWholeDatasetDcpl(count * sizeof(double));
    Handle set(checkId(H5Dcreate2(at.id, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                  dcpl.get(), H5P_DEFAULT),
                       at, name, "cannot create dataset"),
               H5Dclose);
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, getWriteDxpl(), data), at, name,
          "cannot write dataset");
    if (dataset) *dataset = std::move(set);
}

int findDirectDescriptor(hid_t file) {
    const Handle access(H5Fget_access_plist(file), H5Pclose);
    void* handle = nullptr;
    if (access.get() < 0 || H5Pget_driver(access.get()) != H5FD_SEC2 ||
        H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) < 0 || handle == nullptr)
        return -1;
    return *static_cast<int*>(handle);
}

RowWriter::RowWriter(const Location& at, const std::string& name, hid_t type,
                     const std::vector<hsize_t>& dims, hsize_t chunkRows, int gzip, int directFd)
    : at_(at), name_(name), dims_(dims) {
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
                  "rows are written as the file stores them: little-endian");
    const bool isDouble = H5Tequal(type, H5T_IEEE_F64LE) > 0;
    memoryType_ = isDouble ? H5T_NATIVE_DOUBLE : H5T_NATIVE_UCHAR;
    rowBytes_ = isDouble ? sizeof(double) : 1;
    for (size_t d = 1; d < dims.size(); ++d) rowBytes_ *= dims[d];
    Handle space = makeSpace(dims);
    const bool direct = gzip == 0 && dims[0] > 0;
    Handle chunked;  // a compressed (or empty) dataset's own creation properties
    if (!direct) {
        chunked = makeDcpl();
        checkId(chunked.get(), at, name, "cannot create properties");
    }
    if (!direct && dims[0] > 0) {
        std::vector<hsize_t> chunk = dims;
        chunk[0] = std::max<hsize_t>(1, std::min(chunkRows, dims[0]));
        check(H5Pset_chunk(chunked.get(), static_cast<int>(chunk.size()), chunk.data()), at, name,
              "cannot set chunks");
        check(H5Pset_shuffle(chunked.get()), at, name, "cannot set the shuffle filter");
        check(H5Pset_deflate(chunked.get(), static_cast<unsigned>(gzip)), at, name,
              "cannot set deflate");
    }
    set_ = Handle(checkId(H5Dcreate2(at.id, name.c_str(), type, space.get(), H5P_DEFAULT,
                                     direct ? getDirectDcpl() : chunked.get(), H5P_DEFAULT),
                          at, name, "cannot create dataset"),
                  H5Dclose);
    // With a driver other than sec2 (directFd -1) the rows go through HDF5
    // (write() below).
    if (direct && directFd >= 0) {
        const haddr_t offset = H5Dget_offset(set_.get());
        if (offset == HADDR_UNDEF)
            throwError(at.file, at.path + "/" + name, "cannot find where the dataset's values go");
        offset_ = offset;
        fd_ = directFd;
    }
}

void RowWriter::write(hsize_t row, hsize_t rows, const void* data) {
    if (rows == 0) return;
    if (row + rows > dims_[0])
        throw Error(ErrorContext{at_.file, 0, at_.path + "/" + name_, -1},
                    "rows " + std::to_string(row) + " to " + std::to_string(row + rows) +
                        " written to a dataset of " + std::to_string(dims_[0]));
    if (fd_ >= 0) {
        // Not throwError(): this runs outside the writer's lock, so it makes
        // no HDF5 call, not even to read HDF5's error stack.
        if (const int error = writeFully(fd_, data, rowBytes_ * rows, offset_ + rowBytes_ * row))
            throw Error(ErrorContext{at_.file, 0, at_.path + "/" + name_, -1},
                        std::string("cannot write rows: ") +
                            (error < 0 ? "nothing written" : std::strerror(error)));
        return;
    }
    // HDF5's error printing is per thread (a thread-safe build): blocks are
    // written from the run's threads, whose errors come back as Error too.
    thread_local const bool quiet = H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0;
    (void)quiet;
    Handle space(checkId(H5Dget_space(set_.get()), at_, name_, "cannot get dataspace"), H5Sclose);
    std::vector<hsize_t> start(dims_.size(), 0), edge = dims_;
    start[0] = row;
    edge[0] = rows;
    check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, edge.data(),
                              nullptr),
          at_, name_, "cannot select rows");
    Handle memory = makeSpace(edge);
    check(H5Dwrite(set_.get(), memoryType_, memory.get(), space.get(), getWriteDxpl(), data), at_,
          name_, "cannot write dataset");
}

void writeBytes(const Location& at, const std::string& name, hsize_t n, const unsigned char* data,
                Handle* dataset) {
    // Flags are mostly zero: deflate shrinks them by 100x or more at little cost.
    constexpr hsize_t kChunk = 1 << 16;
    Handle space = makeSpace({n});
    Handle dcpl = makeWholeDatasetDcpl(n);
    if (n >= 4096) {
        const hsize_t chunk = n < kChunk ? n : kChunk;
        H5Pset_chunk(dcpl.get(), 1, &chunk);
        H5Pset_deflate(dcpl.get(), 4);
    }
    Handle set(checkId(H5Dcreate2(at.id, name.c_str(), H5T_STD_U8LE, space.get(), H5P_DEFAULT,
                                  dcpl.get(), H5P_DEFAULT),
                       at, name, "cannot create dataset"),
               H5Dclose);
    check(H5Dwrite(set.get(), H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, getWriteDxpl(), data), at, name,
          "cannot write dataset");
    if (dataset) *dataset = std::move(set);
}

void writeStringDataset(const Location& at, const std::string& name, const std::string& text,
                        Handle* dataset) {
    const Handle dcpl = makeDcpl();
    Handle set(checkId(H5Dcreate2(at.id, name.c_str(), getStringType(), getScalarSpace(),
                                  H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                       at, name, "cannot create dataset"),
               H5Dclose);
    const char* data = text.c_str();
    check(H5Dwrite(set.get(), getStringType(), H5S_ALL, H5S_ALL, getWriteDxpl(), &data), at, name,
          "cannot write dataset");
    if (dataset) *dataset = std::move(set);
}

void writeAttribute(hid_t object, const Location& at, const std::string& name,
                    const std::string& value) {
    const char* data = value.c_str();
    writeAttributeRaw(object, at, name, getStringType(), getScalarSpace(), &data);
}

void writeAttribute(hid_t object, const Location& at, const std::string& name,
                    const std::vector<std::string>& values) {
    Handle space = makeSpace({values.size()});
    std::vector<const char*> data;
    for (const std::string& v : values) data.push_back(v.c_str());
    writeAttributeRaw(object, at, name, getStringType(), space.get(), data.data());
}

void writeAttribute(hid_t object, const Location& at, const std::string& name, double value) {
    Handle attr(checkId(H5Acreate2(object, name.c_str(), H5T_IEEE_F64LE, getScalarSpace(),
                                   H5P_DEFAULT, H5P_DEFAULT),
                        at, name, "cannot create attribute"),
                H5Aclose);
    check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), at, name, "cannot write attribute");
}

void writeAttribute(hid_t object, const Location& at, const std::string& name,
                    const std::vector<double>& values) {
    Handle space = makeSpace({values.size()});
    Handle attr(checkId(H5Acreate2(object, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT),
                        at, name, "cannot create attribute"),
                H5Aclose);
    check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, values.data()), at, name,
          "cannot write attribute");
}

namespace {
void writeInts(hid_t object, const Location& at, const std::string& name,
               const std::vector<long>& values, bool scalar) {
    std::vector<int> ints(values.begin(), values.end());
    const Handle space = scalar ? Handle() : makeSpace({values.size()});
    Handle attr(
        checkId(H5Acreate2(object, name.c_str(), H5T_STD_I32LE,
                           scalar ? getScalarSpace() : space.get(), H5P_DEFAULT, H5P_DEFAULT),
                at, name, "cannot create attribute"),
        H5Aclose);
    check(H5Awrite(attr.get(), H5T_NATIVE_INT, ints.data()), at, name, "cannot write attribute");
}
}  // namespace

void writeAttribute(hid_t object, const Location& at, const std::string& name, long value) {
    writeInts(object, at, name, {value}, true);
}

void writeAttribute(hid_t object, const Location& at, const std::string& name,
                    const std::vector<long>& values) {
    writeInts(object, at, name, values, false);
}

// ---------------------------------------------------------------------------
// Reading.

namespace {

herr_t collectName(hid_t, const char* name, const H5L_info_t*, void* data) {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
}

// The attribute `name` of `object`, checked to hold one value of `typeClass`
// (`kind` names it in the message).
Handle openScalarAttribute(hid_t object, const Location& at, const std::string& name,
                           H5T_class_t typeClass, const char* kind) {
    Handle attr(
        checkId(H5Aopen(object, name.c_str(), H5P_DEFAULT), at, name, "cannot open attribute"),
        H5Aclose);
    Handle type(checkId(H5Aget_type(attr.get()), at, name, "cannot read the attribute's type"),
                H5Tclose);
    Handle space(checkId(H5Aget_space(attr.get()), at, name, "cannot read the attribute's shape"),
                 H5Sclose);
    if (H5Tget_class(type.get()) != typeClass || H5Sget_simple_extent_npoints(space.get()) != 1)
        throw Error(ErrorContext{at.file, 0, at.path, -1},
                    "attribute '" + name + "' is not " + kind);
    return attr;
}

}  // namespace

Handle openFile(const std::string& path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported through Error
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) throwError(path, "/", "cannot open as an HDF5 file");
    return Handle(file, H5Fclose);
}

Location openGroup(const Location& parent, const std::string& name, Handle& keep) {
    keep = Handle(checkId(H5Gopen2(parent.id, name.c_str(), H5P_DEFAULT), parent, name,
                          "missing, or not a group"),
                  H5Gclose);
    return Location{keep.get(), parent.file, join(parent, name)};
}

bool hasLink(const Location& at, const std::string& name) {
    const htri_t exists = H5Lexists(at.id, name.c_str(), H5P_DEFAULT);
    check(exists, at, name, "cannot look up the link");
    return exists > 0;
}

void deleteLink(const Location& at, const std::string& name) {
    check(H5Ldelete(at.id, name.c_str(), H5P_DEFAULT), at, name, "cannot remove the link");
}

void deleteAttribute(hid_t object, const Location& at, const std::string& name) {
    check(H5Adelete(object, name.c_str()), at, name, "cannot remove the attribute");
}

std::vector<std::string> listLinks(const Location& at) {
    std::vector<std::string> names;
    if (H5Literate(at.id, H5_INDEX_NAME, H5_ITER_INC, nullptr, collectName, &names) < 0)
        throwError(at.file, at.path, "cannot list the group");
    return names;
}

bool hasAttribute(hid_t object, const Location& at, const std::string& name) {
    const htri_t exists = H5Aexists(object, name.c_str());
    check(exists, at, name, "cannot look up the attribute");
    return exists > 0;
}

std::optional<std::string> readTextAttribute(hid_t object, const Location& at,
                                             const std::string& name) {
    if (!hasAttribute(object, at, name)) return std::nullopt;
    const Handle attr = openScalarAttribute(object, at, name, H5T_STRING, "text");
    const Handle memory = makeStringType();
    char* value = nullptr;
    check(H5Aread(attr.get(), memory.get(), &value), at, name, "cannot read attribute");
    std::string text = value ? value : "";
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    check(H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, &value), at, name,
          "cannot free the attribute's text");
    return text;
}

std::optional<long> readIntAttribute(hid_t object, const Location& at, const std::string& name) {
    if (!hasAttribute(object, at, name)) return std::nullopt;
    const Handle attr = openScalarAttribute(object, at, name, H5T_INTEGER, "an integer");
    long value = 0;
    check(H5Aread(attr.get(), H5T_NATIVE_LONG, &value), at, name, "cannot read attribute");
    return value;
}

}  // namespace jointkin::h5
