// MATLAB v7.3 .mat marker trials through the HDF5 C API.
//
// A v7.3 file is an HDF5 file behind a 512-byte MATLAB preamble (HDF5 finds
// its superblock after it). Each variable is a member of the root group: a
// dataset, or a group for a struct or a sparse matrix, whose attribute
// MATLAB_class names the class ("double", "char", ...). HDF5 stores a MATLAB
// rows x cols array as a dataset of dimensions [cols][rows], so its bytes are
// in MATLAB's column-major order: an N x 3 marker holds the x column, then y,
// then z. Members whose name starts with '#' (#refs#, #subsystem#) hold what
// cells and objects point to, not variables.
//
// Why not matio: matio 1.5 reads MATLAB_class into a NULLTERM string of the
// attribute's size. MATLAB writes the attribute NULLTERM, but h5py and
// hdf5storage write NULLPAD strings that fill the whole size, and the
// conversion drops their last letter ("doubl"), so every variable of a
// Python-written file became "class other". Here the attribute is read in
// its own string type and trimmed of NULs and blanks, whatever the padding.
#include "formats/mat_v73_reader.h"

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "formats/mat_variables.h"
#include "jointkin/error.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {
namespace {

// One HDF5 id, closed with its own function when it goes out of scope.
class Id {
  public:
    Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    Id(const Id&) = delete;
    Id& operator=(const Id&) = delete;
    ~Id() {
        if (id_ >= 0) close_(id_);
    }
    hid_t get() const { return id_; }
    bool isValid() const { return id_ >= 0; }

  private:
    hid_t id_;
    herr_t (*close_)(hid_t);
};

// The innermost message of HDF5's error stack, which is then cleared.
std::string takeHdf5Message() {
    std::string message;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_UPWARD,
        [](unsigned, const H5E_error2_t* error, void* text) -> herr_t {
            if (error->desc && static_cast<std::string*>(text)->empty())
                *static_cast<std::string*>(text) = error->desc;
            return 0;
        },
        &message);
    H5Eclear2(H5E_DEFAULT);
    return message;
}

[[noreturn]] void throwHdf5Error(const std::string& path, const std::string& item,
                                 const std::string& what) {
    const std::string detail = takeHdf5Message();
    throw Error({path, 0, item, -1}, what + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
}

// What the directory pass learns about one variable (no data).
struct Variable {
    std::string name;
    std::string className;  ///< MATLAB_class, or one inferred from the HDF5 type
    bool isComplex = false;
    bool isGroup = false;
    std::vector<hsize_t> dims;  ///< MATLAB order: rows, columns, ...
};

hsize_t countElements(const Variable& v) {
    hsize_t n = v.dims.empty() ? 0 : 1;
    for (hsize_t d : v.dims) n *= d;
    return n;
}

bool isRealDoubleMatrix(const Variable& v) {
    return !v.isGroup && v.className == "double" && !v.isComplex && v.dims.size() == 2;
}

// "247x3 double", "1x2 char", "1x1 struct", as the v5 reader says them.
std::string describeVariable(const Variable& v) {
    std::string shape;
    for (size_t i = 0; i < v.dims.size(); ++i)
        shape += (i > 0 ? "x" : "") + std::to_string(v.dims[i]);
    std::string name = v.className.empty() ? "other" : v.className;
    if (name.find("int") != std::string::npos) name = "integer";  // int8 ... uint64
    if (v.isGroup && name != "struct") name = "sparse";
    return shape + " " + (v.isComplex ? "complex " : "") + name;
}

// The text of a string attribute in its own type, so that no padding
// conversion happens; trailing NULs and blanks removed. Empty if absent.
std::string readStringAttribute(hid_t object, const char* name) {
    if (H5Aexists(object, name) <= 0) return "";
    const Id attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
    if (!attribute.isValid()) return "";
    const Id type(H5Aget_type(attribute.get()), H5Tclose);
    if (!type.isValid() || H5Tget_class(type.get()) != H5T_STRING) return "";
    std::string text;
    if (H5Tis_variable_str(type.get()) > 0) {
        char* value = nullptr;
        if (H5Aread(attribute.get(), type.get(), &value) >= 0 && value) text = value;
        if (value) H5free_memory(value);
    } else {
        std::vector<char> value(H5Tget_size(type.get()));
        if (H5Aread(attribute.get(), type.get(), value.data()) >= 0)
            text.assign(value.begin(), value.end());
    }
    return text::trim(text, text::kWhitespaceOrNul);
}

// The class of a dataset without MATLAB_class (a bare h5py dataset), from
// its HDF5 type.
std::string inferClassName(hid_t type) {
    switch (H5Tget_class(type)) {
        case H5T_FLOAT:
            return H5Tget_size(type) == 8 ? "double" : "single";
        case H5T_INTEGER:
            return "int";
        case H5T_STRING:
            return "char";
        default:
            return "";
    }
}

// Name and shape of the root-group member `name`.
Variable inspectVariable(hid_t file, const std::string& path, const std::string& name) {
    Variable v;
    v.name = name;
    const Id object(H5Oopen(file, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!object.isValid()) throwHdf5Error(path, name, "cannot open the variable");
    v.className = readStringAttribute(object.get(), "MATLAB_class");
    if (H5Iget_type(object.get()) != H5I_DATASET) {
        v.isGroup = true;
        v.dims = {1, 1};
        return v;
    }
    const Id type(H5Dget_type(object.get()), H5Tclose);
    const Id space(H5Dget_space(object.get()), H5Sclose);
    if (!type.isValid() || !space.isValid())
        throwHdf5Error(path, name, "cannot read the variable's type and shape");
    if (v.className.empty()) v.className = inferClassName(type.get());
    v.isComplex = H5Tget_class(type.get()) == H5T_COMPOUND;
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) throwHdf5Error(path, name, "cannot read the variable's shape");
    std::vector<hsize_t> dims(static_cast<size_t>(rank));
    if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
        throwHdf5Error(path, name, "cannot read the variable's shape");
    v.dims.assign(dims.rbegin(), dims.rend());
    if (v.dims.empty()) v.dims = {1, 1};          // a scalar dataset
    if (v.dims.size() == 1) v.dims.push_back(1);  // a 1-D dataset: a column
    if (H5Aexists(object.get(), "MATLAB_empty") > 0) v.dims.assign(v.dims.size(), 0);
    return v;
}

// Every root-group member's name, in HDF5's name order.
std::vector<std::string> listRootNames(hid_t file, const std::string& path) {
    std::vector<std::string> names;
    const auto collect = [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->emplace_back(name);
        return 0;
    };
    if (H5Literate(file, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names) < 0)
        throwHdf5Error(path, "", "cannot list the variables of the v7.3 file");
    return names;
}

// The elements of dataset `name` converted to `memoryType` into `out`, which
// holds countElements() of them.
void readElements(hid_t file, const std::string& path, const std::string& name, hid_t memoryType,
                  void* out) {
    const Id dataset(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!dataset.isValid() ||
        H5Dread(dataset.get(), memoryType, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
        throwHdf5Error(path, name, "cannot read the variable's data");
}

std::vector<double> readDoubles(hid_t file, const std::string& path, const Variable& v) {
    std::vector<double> values(static_cast<size_t>(countElements(v)));
    if (!values.empty()) readElements(file, path, v.name, H5T_NATIVE_DOUBLE, values.data());
    return values;
}

// A char variable's text: MATLAB stores UTF-16 code units as uint16; units
// are ASCII, so anything else becomes '?' and fails the unit parse.
std::string readCharText(hid_t file, const std::string& path, const Variable& v) {
    std::vector<std::uint32_t> codes(static_cast<size_t>(countElements(v)));
    if (!codes.empty()) readElements(file, path, v.name, H5T_NATIVE_UINT32, codes.data());
    std::string text;
    for (std::uint32_t code : codes) text += code < 128 ? static_cast<char>(code) : '?';
    return text::trim(text, text::kWhitespaceOrNul);
}

// Little-endian unsigned integer of `size` bytes at `at`.
std::uint64_t readLittleEndian(const unsigned char* at, int size) {
    std::uint64_t value = 0;
    for (int i = size - 1; i >= 0; --i) value = value << 8 | at[i];
    return value;
}

// Checks the HDF5 superblock and the root group's object header against the
// file's real size before HDF5 opens it: HDF5 1.10 leaks the object header it
// was loading, and cannot shut down cleanly afterwards, when that header
// claims to end past the end of the file's allocated space (found by
// fuzzing). Layout: HDF5 File Format Specification 3.0, sections II.A
// (superblock versions 0 to 3) and IV.A.1 (object header versions 1 and 2).
void checkHdf5Structure(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::error_code ignored;
    const std::uint64_t fileSize = std::filesystem::file_size(path, ignored);
    const auto damaged = [&](const std::string& what) {
        return Error({path, 0, "", -1}, "damaged v7.3 MAT file (HDF5): " + what);
    };
    // `count` bytes at `offset`, fewer where the file ends.
    const auto read = [&](std::uint64_t offset, size_t count) {
        std::vector<unsigned char> bytes(count);
        in.clear();
        in.seekg(static_cast<std::streamoff>(offset));
        in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(count));
        bytes.resize(static_cast<size_t>(std::max<std::streamsize>(in.gcount(), 0)));
        return bytes;
    };
    static const unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    std::uint64_t super = 0;  // the superblock is at 0, 512, 1024, 2048, ...
    std::vector<unsigned char> block;
    for (;; super = super == 0 ? 512 : super * 2) {
        if (super + 8 > fileSize) throw damaged("no HDF5 superblock");
        block = read(super, 96);  // the largest superblock with 8-byte addresses
        if (block.size() >= 8 && std::equal(kSignature, kSignature + 8, block.begin())) break;
    }
    if (block.size() < 16) throw damaged("the file ends inside its superblock");
    const unsigned version = block[8];
    if (version > 3) throw damaged("unknown superblock version " + std::to_string(version));
    const int offsetSize = version < 2 ? block[13] : block[9];
    if (offsetSize != 2 && offsetSize != 4 && offsetSize != 8)
        throw damaged("size of offsets " + std::to_string(offsetSize));
    // Versions 0 and 1: base, free space, end of file, driver, then the root
    // group's entry (link name, object header); 2 and 3: base, extension, end
    // of file, root object header.
    const size_t first = version == 0 ? 24 : version == 1 ? 28 : 12;
    const auto address = [&](int index) {
        const size_t at = first + static_cast<size_t>(index * offsetSize);
        if (at + static_cast<size_t>(offsetSize) > block.size())
            throw damaged("the file ends inside its superblock");
        return readLittleEndian(&block[at], offsetSize);
    };
    const std::uint64_t base = address(0), end = address(2);
    const std::uint64_t root = version < 2 ? address(5) : address(3);
    if (end > fileSize)
        throw damaged("the superblock says the file ends at byte " + std::to_string(end) +
                      ", it has " + std::to_string(fileSize));
    if (base > end || root >= end - base) throw damaged("root group outside the file");
    const std::uint64_t header = base + root;
    const std::vector<unsigned char> prefix = read(header, 32);
    std::uint64_t headerEnd = 0;
    if (prefix.size() >= 16 && prefix[0] == 1) {  // version 1: 16-byte prefix, then messages
        headerEnd = header + 16 + readLittleEndian(&prefix[8], 4);
    } else if (prefix.size() >= 6 && std::equal(prefix.begin(), prefix.begin() + 4, "OHDR")) {
        const unsigned flags = prefix[5];
        const size_t sizeAt = 6 + (flags & 0x20 ? 16 : 0) + (flags & 0x10 ? 4 : 0);
        const int sizeBytes = 1 << (flags & 3);
        if (sizeAt + static_cast<size_t>(sizeBytes) > prefix.size())
            throw damaged("root group truncated");
        headerEnd = header + sizeAt + static_cast<size_t>(sizeBytes) +
                    readLittleEndian(&prefix[sizeAt], sizeBytes) + 4;  // + checksum
    } else {
        throw damaged("no object header where the root group should be");
    }
    if (headerEnd > end)
        throw damaged("the root group's object header ends at byte " + std::to_string(headerEnd) +
                      ", past the end of the file's data (" + std::to_string(end) + ")");
}

bool isIgnoredName(const std::string& name) {
    return name.empty() || name[0] == '#' || name.rfind("__", 0) == 0;
}

}  // namespace

MarkerTrial readMatV73Trial(const std::string& path, const TrialReadOptions& options) {
    checkHdf5Structure(path);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported through Error
    const Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.isValid()) throwHdf5Error(path, "", "cannot open the v7.3 MAT file as HDF5");

    // Directory pass: names, classes and shapes. std::map sorts the markers by
    // name, so the order does not depend on how the file was written.
    std::map<std::string, Variable> markers;
    std::optional<Variable> time, units, rate;
    ErrorCollector problems;
    for (const std::string& name : listRootNames(file.get(), path)) {
        if (isIgnoredName(name)) continue;
        Variable v = inspectVariable(file.get(), path, name);
        if (name == "time") {
            if (!isRealDoubleMatrix(v) || (v.dims[0] != 1 && v.dims[1] != 1) ||
                countElements(v) == 0)
                problems.add({path, 0, name, -1},
                             "must be a double vector (N x 1 or 1 x N, seconds), got " +
                                 describeVariable(v));
            time = std::move(v);
        } else if (name == "units") {
            if (v.isGroup || v.className != "char")
                problems.add(
                    {path, 0, name, -1},
                    "must be a char array (\"mm\", \"cm\" or \"m\"), got " + describeVariable(v));
            units = std::move(v);
        } else if (name == "rate") {
            if (!isRealDoubleMatrix(v) || countElements(v) != 1)
                problems.add(
                    {path, 0, name, -1},
                    "must be a double scalar (frames per second, Hz), got " + describeVariable(v));
            rate = std::move(v);
        } else if (!isRealDoubleMatrix(v) || v.dims[1] != 3 || v.dims[0] == 0) {
            problems.add(
                {path, 0, name, -1},
                "is not a marker (a double N x 3 matrix, N >= 1): got " + describeVariable(v));
        } else {
            markers.emplace(name, std::move(v));
        }
    }
    // No variable can hold more than the file times zlib's largest expansion:
    // refuse corrupt dimensions before allocating for them.
    std::error_code ignored;
    const double limit =
        1032.0 * static_cast<double>(std::filesystem::file_size(path, ignored)) + (1 << 20);
    const auto checkSize = [&](const std::optional<Variable>& v) {
        if (v && 8.0 * static_cast<double>(countElements(*v)) > limit)
            problems.add({path, 0, v->name, -1},
                         "the variable claims " + std::to_string(countElements(*v)) +
                             " elements, more than the file can hold: corrupt");
    };
    for (const auto& [name, v] : markers) checkSize(v);
    checkSize(time);
    checkSize(units);
    problems.throwIfAny();
    std::map<std::string, size_t> markerFrames;
    for (const auto& [name, v] : markers) markerFrames[name] = static_cast<size_t>(v.dims[0]);
    const size_t frameCount = checkMatFrameCounts(
        path, markerFrames,
        time ? std::optional(static_cast<size_t>(countElements(*time))) : std::nullopt);

    MarkerTrial trial;
    trial.sourceFile = path;
    std::optional<std::string> declaredUnit;
    if (units) declaredUnit = readCharText(file.get(), path, *units);
    resolveTrialUnit(declaredUnit, options, {path, 0, "units", -1}, trial);
    const double scale = metresPer(trial.fileUnit);
    trial.time_s = time ? readDoubles(file.get(), path, *time) : std::vector<double>{0.0};
    std::optional<DeclaredRate> declaredRate;
    if (rate)
        declaredRate = DeclaredRate{
            readDoubles(file.get(), path, *rate)[0], "rate variable", {path, 0, "rate", -1}};
    resolveTrialRate(declaredRate, 0, trial);

    // NaN stays NaN, and a sample with any NaN coordinate is missing in all
    // three; exact zeros are real positions, as in the v5 reader.
    const auto n = static_cast<Eigen::Index>(frameCount);
    for (const auto& [name, v] : markers) {
        const std::vector<double> data = readDoubles(file.get(), path, v);
        Eigen::Matrix3Xd positions_m(3, n);
        for (Eigen::Index c = 0; c < 3; ++c)
            for (Eigen::Index f = 0; f < n; ++f)
                positions_m(c, f) = data[static_cast<size_t>(c * n + f)] * scale;
        for (Eigen::Index f = 0; f < n; ++f)
            if (positions_m.col(f).hasNaN()) positions_m.col(f).setConstant(kNaN);
        trial.addMarker(name, std::move(positions_m));
    }
    return trial;
}

}  // namespace jointkin
