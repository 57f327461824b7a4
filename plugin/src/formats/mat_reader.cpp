// MATLAB .mat marker trials: v5 through matio's C API, v7.3 through HDF5
// (mat_v73_reader.cpp).
//
// Layout, as in the homework of the source document: one real double variable
// per marker, 1x3 (static trial) or Nx3 (dynamic trial, MATLAB column-major so
// the data are the x column, then y, then z), a `time` vector (Nx1 or 1xN,
// seconds; may be absent only for a single frame), an optional char variable
// `units` ("mm", "cm", "m") and an optional double scalar `rate` (Hz).
#include <matio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "formats/mat_v5_check.h"
#include "formats/mat_v5_elements.h"
#include "formats/mat_v5_reader.h"
#include "formats/mat_v73_reader.h"
#include "formats/mat_variables.h"
#include "jointkin/error.h"
#include "jointkin/mat_mapped_trial.h"
#include "jointkin/trial_io.h"
#include "support/core_plan.h"
#include "support/input_file.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {
namespace {

// RAII for matio objects, so every path (including throws) frees them.
struct MatFileCloser {
    void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct MatVarFreer {
    void operator()(matvar_t* var) const { Mat_VarFree(var); }
};
using MatFilePtr = std::unique_ptr<mat_t, MatFileCloser>;
using MatVarPtr = std::unique_ptr<matvar_t, MatVarFreer>;

// What the directory pass learns about one variable (no data).
struct VarInfo {
    matio_classes classType = MAT_C_EMPTY;
    bool isComplex = false;
    std::vector<size_t> dims;
};

VarInfo getInfo(const matvar_t& var) {
    VarInfo info;
    info.classType = var.class_type;
    info.isComplex = var.isComplex != 0;
    if (var.dims) info.dims.assign(var.dims, var.dims + std::max(var.rank, 0));
    return info;
}

bool isRealDoubleMatrix(const VarInfo& info) {
    return info.classType == MAT_C_DOUBLE && !info.isComplex && info.dims.size() == 2;
}

size_t countElements(const VarInfo& info) {
    size_t n = info.dims.empty() ? 0 : 1;
    for (size_t d : info.dims) n *= d;
    return n;
}

// "247x3 double", "1x2 char", "3x3x2 complex double".
std::string describeVariable(const VarInfo& info) {
    std::string shape;
    for (size_t i = 0; i < info.dims.size(); ++i)
        shape += (i > 0 ? "x" : "") + std::to_string(info.dims[i]);
    const char* className = "other";
    switch (info.classType) {
        case MAT_C_DOUBLE:
            className = "double";
            break;
        case MAT_C_SINGLE:
            className = "single";
            break;
        case MAT_C_CHAR:
            className = "char";
            break;
        case MAT_C_STRUCT:
            className = "struct";
            break;
        case MAT_C_CELL:
            className = "cell";
            break;
        case MAT_C_SPARSE:
            className = "sparse";
            break;
        case MAT_C_INT8:
        case MAT_C_UINT8:
        case MAT_C_INT16:
        case MAT_C_UINT16:
        case MAT_C_INT32:
        case MAT_C_UINT32:
        case MAT_C_INT64:
        case MAT_C_UINT64:
            className = "integer";
            break;
        default:
            break;
    }
    return shape + " " + (info.isComplex ? "complex " : "") + className;
}

MatVarPtr readVariable(mat_t* mat, const std::string& path, const std::string& name) {
    MatVarPtr var(Mat_VarRead(mat, name.c_str()));
    if (!var || !var->data) throw Error({path, 0, name, -1}, "cannot read the variable's data");
    return var;
}

// Bytes of one code unit of a char variable's data as matio holds it.
size_t findCharUnitBytes(matio_types type) {
    switch (type) {
        case MAT_T_UINT16:
        case MAT_T_INT16:
        case MAT_T_UTF16:
            return 2;
        case MAT_T_UINT32:
        case MAT_T_INT32:
        case MAT_T_UTF32:
            return 4;
        default:
            return 1;
    }
}

// Text of a char variable's first `count` code units of `unitBytes` bytes
// each (at most what `bytes` holds), or of '?' when `isText` is false. Units
// are ASCII, so anything else becomes '?' and fails the unit parse with the
// text.
std::string decodeCharUnits(const void* data, size_t bytes, size_t unitBytes, bool isText,
                            size_t count) {
    count = std::min(count, bytes / unitBytes);
    std::string text;
    text.reserve(count);
    for (size_t i = 0; i < count; ++i) {
        std::uint32_t code = '?';
        if (isText && unitBytes == 1) code = static_cast<const std::uint8_t*>(data)[i];
        if (isText && unitBytes == 2) code = static_cast<const std::uint16_t*>(data)[i];
        if (isText && unitBytes == 4) code = static_cast<const std::uint32_t*>(data)[i];
        text += code < 128 ? static_cast<char>(code) : '?';
    }
    return text::trim(text, text::kWhitespaceOrNul);  // a char matrix may be padded with NULs
}

// Text of a char variable as matio hands it over: 8-, 16- or 32-bit code
// units depending on version and writer (MATLAB writes UTF-16).
std::string readCharText(const matvar_t& var, size_t count) {
    bool isText = false;
    switch (var.data_type) {
        case MAT_T_UINT8:
        case MAT_T_INT8:
        case MAT_T_UTF8:
        case MAT_T_UINT16:
        case MAT_T_INT16:
        case MAT_T_UTF16:
        case MAT_T_UINT32:
        case MAT_T_INT32:
        case MAT_T_UTF32:
            isText = true;
            break;
        default:
            break;
    }
    return decodeCharUnits(var.data, var.nbytes, findCharUnitBytes(var.data_type), isText, count);
}

// The values of a real double matrix, column-major, read through the header
// `var` the directory pass kept. Mat_VarRead(name) would instead rewind and
// re-parse every variable before this one, nested cells and structs
// included, once per marker.
std::vector<double> readMatioDoubles(mat_t* mat, matvar_t& var, const std::string& path,
                                     const std::string& name) {
    const size_t count = var.rank == 2 ? var.dims[0] * var.dims[1] : 0;
    if (var.rank != 2 || count > static_cast<size_t>(std::numeric_limits<int>::max()))
        throw Error({path, 0, name, -1}, "too large to read");
    std::vector<double> values(count);
    if (Mat_VarReadDataLinear(mat, &var, values.data(), 0, 1, static_cast<int>(count)) != 0)
        throw Error({path, 0, name, -1}, "cannot read the variable's data");
    return values;
}

// Frames [begin, begin + count) of a marker from its x, y and z columns into
// positions_m (3 x N), in metres, in one pass: a sample with any NaN
// coordinate becomes NaN in all three.
void storeMarkerFrames(const double* x, const double* y, const double* z, Eigen::Index begin,
                       Eigen::Index count, double scale, Eigen::Matrix3Xd& positions_m) {
    double* out = positions_m.data() + 3 * begin;
    for (Eigen::Index f = 0; f < count; ++f)
        storeMarkerSample(x[f], y[f], z[f], scale, out[3 * f], out[3 * f + 1], out[3 * f + 2]);
}

// An uncompressed marker variable (N x 3, column-major) in metres into
// `positions_m` (3 x N), read in pieces of frames (its x, y and z columns
// side by side) through one small reused buffer, so reading a trial touches
// no fresh memory beyond the positions themselves, each written once.
// readColumn(c, begin, count, into) reads `count` values of column c from
// frame `begin`.
template <class ReadColumn>
void readMarkerInPieces(Eigen::Index n, double scale, Eigen::Matrix3Xd& positions_m,
                        std::vector<double>& piece, ReadColumn readColumn) {
    constexpr Eigen::Index kPiece = 1 << 13;  // 3 x 64 KB of doubles: stays in the cache
    const Eigen::Index size = std::min(kPiece, n);
    piece.resize(static_cast<size_t>(3 * size));
    for (Eigen::Index begin = 0; begin < n; begin += kPiece) {
        const Eigen::Index count = std::min(kPiece, n - begin);
        for (Eigen::Index c = 0; c < 3; ++c) readColumn(c, begin, count, piece.data() + c * size);
        storeMarkerFrames(piece.data(), piece.data() + size, piece.data() + 2 * size, begin, count,
                          scale, positions_m);
    }
}

// The data of a marker variable through matio, NaN samples made whole: in
// pieces when uncompressed, a compressed one inflated once, whole.
void readMarkerPositions(mat_t* mat, matvar_t& var, const std::string& path,
                         const std::string& name, Eigen::Index n, double scale,
                         Eigen::Matrix3Xd& positions_m, std::vector<double>& piece) {
    if (var.compression != MAT_COMPRESSION_NONE || var.rank != 2) {
        const std::vector<double> data = readMatioDoubles(mat, var, path, name);
        storeMarkerFrames(data.data(), data.data() + n, data.data() + 2 * n, 0, n, scale,
                          positions_m);
        return;
    }
    readMarkerInPieces(
        n, scale, positions_m, piece,
        [&](Eigen::Index c, Eigen::Index begin, Eigen::Index count, double* into) {
            if (Mat_VarReadDataLinear(mat, &var, into, static_cast<int>(c * n + begin), 1,
                                      static_cast<int>(count)) != 0)
                throw Error({path, 0, name, -1}, "cannot read the variable's data");
        });
}

bool isIgnoredName(const std::string& name) {
    return name.rfind("__", 0) == 0;
}

// Runs body(0) here and body(1) ... body(threads - 1) on threads of their
// own, then rethrows the first failure.
void runOnThreads(int threads, const std::function<void(int)>& body) {
    std::vector<std::thread> helpers;
    std::vector<std::exception_ptr> failures(static_cast<size_t>(threads));
    for (int t = 1; t < threads; ++t)
        helpers.emplace_back([&, t] {
            nameThisThread("jk-read" + std::to_string(t));
            try {
                body(t);
            } catch (...) {
                failures[static_cast<size_t>(t)] = std::current_exception();
            }
        });
    try {
        body(0);
    } catch (...) {
        failures[0] = std::current_exception();
    }
    for (std::thread& helper : helpers) helper.join();
    for (const std::exception_ptr& failure : failures)
        if (failure) std::rethrow_exception(failure);
}

// Where readMatV5Trial() finds a v5 file's variables and reads their values:
// through matio, or from the file's bytes in memory.
class V5Variables {
  public:
    virtual ~V5Variables() = default;
    /// The next variable of the file, in file order: its name and shape.
    /// False after the last.
    virtual bool readNext(std::string& name, VarInfo& info) = 0;
    /// Keeps the variable readNext() gave last, for readDoubles() and
    /// readMarker().
    virtual void keep() = 0;
    virtual std::uint64_t getFileSize() const = 0;
    /// The text of the char variable `name`: its first `count` code units.
    virtual std::string readText(const std::string& name, size_t count) = 0;
    /// The values of a kept real double matrix, column-major.
    virtual std::vector<double> readDoubles(const std::string& name) = 0;
    /// The kept markers `names` (N x 3 each) in metres into `positions`
    /// (3 x N each), the k-th on thread k % threads, when the file is
    /// uncompressed and large enough to be worth the threads.
    virtual void readMarkers(const std::vector<std::string>& names, Eigen::Index n, double scale,
                             int threads, std::vector<Eigen::Matrix3Xd>& positions) = 0;
};

// More marker doubles than this are read on several threads: below 32 MB a
// thread costs more than it saves.
constexpr double kParallelDoubles = 1 << 22;

int findReadThreads(bool uncompressed, Eigen::Index n, size_t markers, int threads) {
    return uncompressed && 3.0 * static_cast<double>(n * static_cast<Eigen::Index>(markers)) >=
                               kParallelDoubles
               ? std::max(1, std::min<int>(threads, static_cast<int>(markers)))
               : 1;
}

class MatioVariables final : public V5Variables {
  public:
    explicit MatioVariables(const std::string& path)
        : path_(path), mat_(Mat_Open(path.c_str(), MAT_ACC_RDONLY)) {
        if (!mat_)
            throw Error({path, 0, "", -1},
                        "cannot open the file as a MATLAB .mat file (missing, unreadable or "
                        "not a MAT file)");
    }

    bool readNext(std::string& name, VarInfo& info) override {
        last_.reset(Mat_VarReadNextInfo(mat_.get()));
        if (!last_) return false;
        name = last_->name ? last_->name : "";
        info = getInfo(*last_);
        return true;
    }
    void keep() override {
        const std::string name = last_->name ? last_->name : "";
        headers_[name] = std::move(last_);
    }
    std::uint64_t getFileSize() const override {
        std::error_code ignored;
        return std::filesystem::file_size(path_, ignored);
    }
    std::string readText(const std::string& name, size_t count) override {
        const MatVarPtr var = readVariable(mat_.get(), path_, name);
        return readCharText(*var, count);
    }
    std::vector<double> readDoubles(const std::string& name) override {
        return readMatioDoubles(mat_.get(), *headers_.at(name), path_, name);
    }
    // An uncompressed v5 file of a long trial is read on several threads,
    // each through a handle of its own (matio's reads are not shared).
    void readMarkers(const std::vector<std::string>& names, Eigen::Index n, double scale,
                     int threads, std::vector<Eigen::Matrix3Xd>& positions) override {
        bool uncompressed = Mat_GetVersion(mat_.get()) == MAT_FT_MAT5;
        for (const auto& [name, var] : headers_)
            uncompressed = uncompressed && var->compression == MAT_COMPRESSION_NONE;
        threads = findReadThreads(uncompressed, n, names.size(), threads);
        const std::set<std::string> wanted(names.begin(), names.end());
        runOnThreads(threads, [&](int t) {
            MatFilePtr own;
            std::map<std::string, MatVarPtr> ownHeaders;
            if (t > 0) {
                own.reset(Mat_Open(path_.c_str(), MAT_ACC_RDONLY));
                if (!own) throw Error({path_, 0, "", -1}, "cannot open the file again to read it");
                while (MatVarPtr var{Mat_VarReadNextInfo(own.get())})
                    if (var->name && wanted.count(var->name))
                        ownHeaders[var->name] = std::move(var);
            }
            mat_t* from = t > 0 ? own.get() : mat_.get();
            std::map<std::string, MatVarPtr>& varHeaders = t > 0 ? ownHeaders : headers_;
            std::vector<double> piece;
            for (size_t k = static_cast<size_t>(t); k < names.size();
                 k += static_cast<size_t>(threads)) {
                // No huge-page advice: on this machine one run in three of a
                // compressed million-frame trial then took 1.3-1.8 s instead
                // of 0.3 (docs/data-path.md).
                positions[k].resize(3, n);
                readMarkerPositions(from, *varHeaders.at(names[k]), path_, names[k], n, scale,
                                    positions[k], piece);
            }
        });
    }

  private:
    std::string path_;
    MatFilePtr mat_;
    MatVarPtr last_;
    std::map<std::string, MatVarPtr> headers_;
};

// A file whose every variable readMatV5Trial() may read is stored the plain
// way (real doubles as miDOUBLE, ASCII text in 8- or 16-bit units, nothing
// compressed, no name twice), read from its bytes in memory: what matio would
// give, with no system call for a file in a buffer. make() declines any other
// file, and matio reads it (and words its errors).
class MemoryVariables final : public V5Variables {
  public:
    static std::unique_ptr<MemoryVariables> make(const MappedFile& file) {
        std::optional<std::vector<MatV5Variable>> listed =
            listMatV5Variables(file.data(), file.size());
        if (!listed) return nullptr;
        std::set<std::string> seen;
        for (const MatV5Variable& var : *listed) {
            if (var.name.empty() || isIgnoredName(var.name)) continue;
            if (!seen.insert(var.name).second) return nullptr;
            const bool plain =
                var.arrayClass == mxCHAR ? isPlainText(file, var) : isPlainDoubles(var);
            if (!plain) return nullptr;
        }
        return std::unique_ptr<MemoryVariables>(new MemoryVariables(file, std::move(*listed)));
    }

    bool readNext(std::string& name, VarInfo& info) override {
        if (next_ == variables_.size()) return false;
        const MatV5Variable& var = variables_[next_++];
        name = var.name;
        info.classType = static_cast<matio_classes>(var.arrayClass);
        info.isComplex = var.isComplex;
        info.dims.assign(var.dims.begin(), var.dims.end());
        return true;
    }
    void keep() override {}
    std::uint64_t getFileSize() const override { return file_.size(); }
    std::string readText(const std::string& name, size_t count) override {
        const MatElement& real = find(name).real;
        std::vector<unsigned char> bytes(real.bytes);
        file_.readAt(bytes.data(), bytes.size(), real.dataAt);
        return decodeCharUnits(bytes.data(), bytes.size(), getTextUnitBytes(real.type), true,
                               count);
    }
    std::vector<double> readDoubles(const std::string& name) override {
        const MatElement& real = find(name).real;
        std::vector<double> values(real.bytes / sizeof(double));
        file_.readAt(values.data(), real.bytes, real.dataAt);
        return values;
    }
    // From the buffer in place, or through the descriptor of a mapped file a
    // piece at a time into a reused buffer (its x, y and z columns side by
    // side), so reading a trial touches no fresh memory beyond the positions
    // themselves, each written once.
    void readMarkers(const std::vector<std::string>& names, Eigen::Index n, double scale,
                     int threads, std::vector<Eigen::Matrix3Xd>& positions) override {
        threads = findReadThreads(true, n, names.size(), threads);
        runOnThreads(threads, [&](int t) {
            std::vector<double> piece;
            for (size_t k = static_cast<size_t>(t); k < names.size();
                 k += static_cast<size_t>(threads)) {
                const std::uint64_t xAt = find(names[k]).real.dataAt;
                positions[k].resize(3, n);
                if (!file_.isMapped()) {
                    const auto* x = reinterpret_cast<const double*>(file_.data() + xAt);
                    storeMarkerFrames(x, x + n, x + 2 * n, 0, n, scale, positions[k]);
                    continue;
                }
                readMarkerInPieces(
                    n, scale, positions[k], piece,
                    [&](Eigen::Index c, Eigen::Index begin, Eigen::Index count, double* into) {
                        file_.readAt(
                            into, static_cast<size_t>(count) * sizeof(double),
                            xAt + static_cast<std::uint64_t>(c * n + begin) * sizeof(double));
                    });
            }
        });
    }

  private:
    MemoryVariables(const MappedFile& file, std::vector<MatV5Variable> variables)
        : file_(file), variables_(std::move(variables)) {}

    static size_t getTextUnitBytes(std::uint32_t type) { return type == miUINT16 ? 2 : 1; }

    // A real double matrix stored as miDOUBLE: the values as they are.
    static bool isPlainDoubles(const MatV5Variable& var) {
        std::uint64_t count = 1;
        for (std::uint64_t d : var.dims) count *= d;
        return var.arrayClass == mxDOUBLE && !var.isComplex && var.dims.size() == 2 &&
               var.real.type == miDOUBLE && var.real.bytes == 8 * count &&
               var.real.dataAt % alignof(double) == 0;
    }
    // ASCII text in 8-bit (miUTF8, miUINT8) or 16-bit (miUINT16) units, one
    // per element.
    static bool isPlainText(const MappedFile& file, const MatV5Variable& var) {
        const std::uint32_t type = var.real.type;
        if (var.isComplex || (type != miUTF8 && type != miUINT8 && type != miUINT16)) return false;
        std::uint64_t count = 1;
        for (std::uint64_t d : var.dims) count *= d;
        const size_t unit = getTextUnitBytes(type);
        if (var.real.bytes != unit * count || var.real.bytes > 4096) return false;
        std::vector<unsigned char> bytes(var.real.bytes);
        file.readAt(bytes.data(), bytes.size(), var.real.dataAt);
        for (size_t i = 0; i < bytes.size(); i += unit)
            if (bytes[i] >= 128 || (unit == 2 && bytes[i + 1] != 0)) return false;
        return true;
    }

    const MatV5Variable& find(const std::string& name) const {
        for (const MatV5Variable& var : variables_)
            if (var.name == name) return var;
        throw std::logic_error("MemoryVariables: no variable " + name);
    }

    const MappedFile& file_;
    std::vector<MatV5Variable> variables_;
    size_t next_ = 0;
};

}  // namespace

MarkerTrial readMatTrial(const std::string& path, const TrialReadOptions& options) {
    // v7.3 goes through HDF5 directly (mat_v73_reader.cpp); a v5 file is
    // checked element by element before matio trusts its sizes. A small
    // file is read once, and the check and the reader take its bytes from
    // there.
    // A large file is read as before, through the stream and matio: a file
    // cut short while it is read is then an Error, where its mapping would
    // raise SIGBUS.
    const std::uint64_t size = checkInputFile(path, InputKind::Trial);
    const std::shared_ptr<const MappedFile> file =
        size < MappedFile::kReadWholeBytes ? MappedFile::open(path) : nullptr;
    if (!file || file->isMapped()) {  // large, empty or unreadable: the check and matio say why
        if (checkMatFileLayout(path) == MatFileFormat::V73) return readMatV73Trial(path, options);
        return readMatV5Trial(path, options, true);
    }
    if (checkMatFileLayout(path, file->data(), file->size()) == MatFileFormat::V73)
        return readMatV73Trial(path, options);
    return readMatV5Trial(path, options, true, {}, file.get());
}

MarkerTrial readMatV5Trial(const std::string& path, const TrialReadOptions& options,
                           bool readPositions, const TimeColumn& mappedTime,
                           const MappedFile* file) {
    std::unique_ptr<V5Variables> source;
    if (file) source = MemoryVariables::make(*file);
    if (!source) source = std::make_unique<MatioVariables>(path);

    // Directory pass: names and shapes only; the markers, `time` and `rate`
    // are kept for reading their data. std::map sorts the markers by name, so
    // the order does not depend on how the file was written.
    std::map<std::string, VarInfo> markers;
    std::optional<VarInfo> timeInfo, unitsInfo, rateInfo;
    ErrorCollector problems;
    std::set<std::string> seen;
    std::string varName;
    VarInfo varInfo;
    while (source->readNext(varName, varInfo)) {
        const std::string& name = varName;
        const VarInfo& info = varInfo;
        // MATLAB never writes two variables of one name; in a damaged file
        // which one is meant is unknowable (and `units` was sized by the
        // last and read from the first: found by fuzz_mat).
        if (!name.empty() && !isIgnoredName(name) && !seen.insert(name).second) {
            problems.add({path, 0, name, -1},
                         "the file holds two variables of this name: corrupt or not written "
                         "by MATLAB");
            continue;
        }
        if (name == "rate") {
            if (!isRealDoubleMatrix(info) || countElements(info) != 1)
                problems.add({path, 0, name, -1},
                             "must be a double scalar (frames per second, Hz), got " +
                                 describeVariable(info));
            rateInfo = info;
            source->keep();
            continue;
        }
        if (name.empty() || isIgnoredName(name)) continue;
        if (name == "time") {
            const bool isVector =
                isRealDoubleMatrix(info) && (info.dims[0] == 1 || info.dims[1] == 1);
            if (!isVector || countElements(info) == 0)
                problems.add({path, 0, name, -1},
                             "must be a double vector (N x 1 or 1 x N, seconds), got " +
                                 describeVariable(info));
            timeInfo = info;
            source->keep();
        } else if (name == "units") {
            if (info.classType != MAT_C_CHAR)
                problems.add({path, 0, name, -1},
                             "must be a char array (\"mm\", \"cm\" or \"m\"), got " +
                                 describeVariable(info));
            unitsInfo = info;
        } else if (!isRealDoubleMatrix(info) || info.dims[1] != 3 || info.dims[0] == 0) {
            problems.add(
                {path, 0, name, -1},
                "is not a marker (a double N x 3 matrix, N >= 1): got " + describeVariable(info));
        } else {
            markers[name] = info;
            source->keep();
        }
    }
    // No variable can hold more than the file (times zlib's largest
    // expansion, for compressed v5 and v7.3 data): refuse corrupt dimensions
    // before matio allocates for them.
    {
        const double limit = 1032.0 * static_cast<double>(source->getFileSize()) + (1 << 20);
        auto checkSize = [&](const std::string& name, const VarInfo& info) {
            double elements = 1;
            for (size_t d : info.dims) elements *= static_cast<double>(d);
            if (elements * 8 > limit)
                problems.add({path, 0, name, -1},
                             "the variable claims " + std::to_string(elements) +
                                 " elements, more than the file can hold: corrupt");
        };
        for (const auto& [name, info] : markers) checkSize(name, info);
        if (timeInfo) checkSize("time", *timeInfo);
        if (unitsInfo) checkSize("units", *unitsInfo);
    }
    problems.throwIfAny();
    std::map<std::string, size_t> markerFrames;
    for (const auto& [name, info] : markers) markerFrames[name] = info.dims[0];
    const size_t frameCount = checkMatFrameCounts(
        path, markerFrames, timeInfo ? std::optional(countElements(*timeInfo)) : std::nullopt);

    // Unit rule: the file's own `units` wins; an option that disagrees with it
    // is an error rather than a silent override.
    MarkerTrial trial;
    trial.sourceFile = path;
    std::optional<std::string> declared;
    if (unitsInfo) declared = source->readText("units", countElements(*unitsInfo));
    resolveTrialUnit(declared, options, {path, 0, "units", -1}, trial);
    const double scale = metresPer(trial.fileUnit);

    const auto n = static_cast<Eigen::Index>(frameCount);
    if (timeInfo && !mappedTime.empty() && mappedTime.size() == countElements(*timeInfo)) {
        // 8 MB for a million frames: matio's reads of it took 10-17 ms, a
        // copy into new memory 10-20 ms.
        trial.time_s = mappedTime;
    } else if (timeInfo) {
        trial.time_s = source->readDoubles("time");
    } else {
        trial.time_s = {0.0};
    }
    std::optional<DeclaredRate> declaredRate;
    if (rateInfo)
        declaredRate =
            DeclaredRate{source->readDoubles("rate")[0], "rate variable", {path, 0, "rate", -1}};
    resolveTrialRate(declaredRate, 0, trial);

    // NaN stays NaN. A row of three exact zeros is kept as a real position:
    // MATLAB users mark gaps with NaN, and the origin is a legal position.
    // Every marker into its own array; the positions are the only large fresh
    // memory.
    std::vector<std::string> names;
    for (const auto& [name, info] : markers) names.push_back(name);
    if (!readPositions) {
        trial.labels = names;
        return trial;
    }
    std::vector<Eigen::Matrix3Xd> positions(names.size());
    source->readMarkers(names, n, scale, options.threads, positions);
    for (size_t k = 0; k < names.size(); ++k) trial.addMarker(names[k], std::move(positions[k]));
    return trial;
}

}  // namespace jointkin
