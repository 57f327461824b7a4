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
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "formats/mat_v5_check.h"
#include "formats/mat_v5_reader.h"
#include "formats/mat_v73_reader.h"
#include "formats/mat_variables.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"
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

// Text of a char variable. matio hands chars over as 8-, 16- or 32-bit code
// units depending on version and writer (MATLAB writes UTF-16); units are
// ASCII, so anything else becomes '?' and fails the unit parse with the text.
std::string readCharText(const matvar_t& var, size_t count) {
    // Never past the data matio holds, whatever the dimensions claim.
    const size_t unitBytes = findCharUnitBytes(var.data_type);
    count = std::min(count, var.nbytes / unitBytes);
    std::string text;
    text.reserve(count);
    for (size_t i = 0; i < count; ++i) {
        std::uint32_t code = 0;
        switch (var.data_type) {
            case MAT_T_UINT8:
            case MAT_T_INT8:
            case MAT_T_UTF8:
                code = static_cast<const std::uint8_t*>(var.data)[i];
                break;
            case MAT_T_UINT16:
            case MAT_T_INT16:
            case MAT_T_UTF16:
                code = static_cast<const std::uint16_t*>(var.data)[i];
                break;
            case MAT_T_UINT32:
            case MAT_T_INT32:
            case MAT_T_UTF32:
                code = static_cast<const std::uint32_t*>(var.data)[i];
                break;
            default:
                code = '?';
                break;
        }
        text += code < 128 ? static_cast<char>(code) : '?';
    }
    return text::trim(text, text::kWhitespaceOrNul);  // a char matrix may be padded with NULs
}

// The values of a real double matrix, column-major, read through the header
// `var` the directory pass kept. Mat_VarRead(name) would instead rewind and
// re-parse every variable before this one, nested cells and structs
// included, once per marker.
std::vector<double> readDoubles(mat_t* mat, matvar_t& var, const std::string& path,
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

// The data of a marker variable (N x 3, column-major) in metres into
// `positions_m` (3 x N), NaN samples made whole. An uncompressed variable is
// read in pieces of frames (its x, y and z columns side by side) through one
// small reused buffer, so reading a trial touches no fresh memory beyond the
// positions themselves, each written once; a compressed one is inflated
// once, whole.
void readMarkerPositions(mat_t* mat, matvar_t& var, const std::string& path,
                         const std::string& name, Eigen::Index n, double scale,
                         Eigen::Matrix3Xd& positions_m, std::vector<double>& piece) {
    constexpr Eigen::Index kPiece = 1 << 13;  // 3 x 64 KB of doubles: stays in the cache
    if (var.compression != MAT_COMPRESSION_NONE || var.rank != 2) {
        const std::vector<double> data = readDoubles(mat, var, path, name);
        storeMarkerFrames(data.data(), data.data() + n, data.data() + 2 * n, 0, n, scale,
                          positions_m);
        return;
    }
    const Eigen::Index size = std::min(kPiece, n);
    piece.resize(static_cast<size_t>(3 * size));
    for (Eigen::Index begin = 0; begin < n; begin += kPiece) {
        const Eigen::Index count = std::min(kPiece, n - begin);
        for (Eigen::Index c = 0; c < 3; ++c)
            if (Mat_VarReadDataLinear(mat, &var, piece.data() + c * size,
                                      static_cast<int>(c * n + begin), 1,
                                      static_cast<int>(count)) != 0)
                throw Error({path, 0, name, -1}, "cannot read the variable's data");
        storeMarkerFrames(piece.data(), piece.data() + size, piece.data() + 2 * size, begin, count,
                          scale, positions_m);
    }
}

bool isIgnoredName(const std::string& name) {
    return name.rfind("__", 0) == 0;
}

}  // namespace

MarkerTrial readMatTrial(const std::string& path, const TrialReadOptions& options) {
    // v7.3 goes through HDF5 directly (mat_v73_reader.cpp); a v5 file is
    // checked element by element before matio trusts its sizes.
    if (checkMatFileLayout(path) == MatFileFormat::V73) return readMatV73Trial(path, options);
    return readMatV5Trial(path, options, true);
}

MarkerTrial readMatV5Trial(const std::string& path, const TrialReadOptions& options,
                           bool readPositions, const TimeColumn& mappedTime) {
    MatFilePtr mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
    if (!mat)
        throw Error({path, 0, "", -1},
                    "cannot open the file as a MATLAB .mat file (missing, unreadable or "
                    "not a MAT file)");

    // Directory pass: names and shapes only; the headers of the markers and
    // of `time` are kept for reading their data. std::map sorts the markers
    // by name, so the order does not depend on how the file was written.
    std::map<std::string, VarInfo> markers;
    std::map<std::string, MatVarPtr> headers;
    std::optional<VarInfo> timeInfo, unitsInfo, rateInfo;
    ErrorCollector problems;
    std::set<std::string> seen;
    while (MatVarPtr var{Mat_VarReadNextInfo(mat.get())}) {
        const std::string name = var->name ? var->name : "";
        const VarInfo info = getInfo(*var);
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
            headers[name] = std::move(var);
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
            headers[name] = std::move(var);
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
            headers[name] = std::move(var);
        }
    }
    // No variable can hold more than the file (times zlib's largest
    // expansion, for compressed v5 and v7.3 data): refuse corrupt dimensions
    // before matio allocates for them.
    {
        std::error_code ignored;
        const double limit =
            1032.0 * static_cast<double>(std::filesystem::file_size(path, ignored)) + (1 << 20);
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
    if (unitsInfo) {
        const MatVarPtr var = readVariable(mat.get(), path, "units");
        declared = readCharText(*var, countElements(*unitsInfo));
    }
    resolveTrialUnit(declared, options, {path, 0, "units", -1}, trial);
    const double scale = metresPer(trial.fileUnit);

    const auto n = static_cast<Eigen::Index>(frameCount);
    if (timeInfo && !mappedTime.empty() && mappedTime.size() == countElements(*timeInfo)) {
        // 8 MB for a million frames: matio's reads of it took 10-17 ms, a
        // copy into new memory 10-20 ms.
        trial.time_s = mappedTime;
    } else if (timeInfo) {
        trial.time_s = readDoubles(mat.get(), *headers.at("time"), path, "time");
    } else {
        trial.time_s = {0.0};
    }
    std::optional<DeclaredRate> declaredRate;
    if (rateInfo)
        declaredRate = DeclaredRate{readDoubles(mat.get(), *headers.at("rate"), path, "rate")[0],
                                    "rate variable",
                                    {path, 0, "rate", -1}};
    resolveTrialRate(declaredRate, 0, trial);

    // NaN stays NaN. A row of three exact zeros is kept as a real position:
    // MATLAB users mark gaps with NaN, and the origin is a legal position.
    // Every marker into its own array; the positions are the only large fresh
    // memory. An uncompressed v5 file of a long trial is read on several
    // threads, each through a handle of its own (matio's reads are not shared).
    std::vector<std::string> names;
    for (const auto& [name, info] : markers) names.push_back(name);
    if (!readPositions) {
        trial.labels = names;
        return trial;
    }
    std::vector<Eigen::Matrix3Xd> positions(names.size());
    auto readRange = [&](mat_t* from, std::map<std::string, MatVarPtr>& varHeaders, size_t first,
                         size_t step) {
        std::vector<double> piece;
        for (size_t k = first; k < names.size(); k += step) {
            Eigen::Matrix3Xd& positions_m = positions[k];
            // No huge-page advice: on this machine one run in three of a
            // compressed million-frame trial then took 1.3-1.8 s instead of
            // 0.3 (docs/data-path.md).
            positions_m.resize(3, n);
            readMarkerPositions(from, *varHeaders.at(names[k]), path, names[k], n, scale,
                                positions_m, piece);
        }
    };
    bool uncompressed = Mat_GetVersion(mat.get()) == MAT_FT_MAT5;
    for (const auto& [name, var] : headers)
        uncompressed = uncompressed && var->compression == MAT_COMPRESSION_NONE;
    constexpr double kParallelDoubles = 1 << 22;  // below 32 MB a thread costs more than it saves
    const int threads =
        uncompressed && 3.0 * static_cast<double>(n * names.size()) >= kParallelDoubles
            ? std::max(1, std::min<int>(options.threads, static_cast<int>(names.size())))
            : 1;
    std::vector<std::thread> helpers;
    std::vector<std::exception_ptr> failures(threads);
    for (int t = 1; t < threads; ++t)
        helpers.emplace_back([&, t] {
            try {
                MatFilePtr own(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
                if (!own) throw Error({path, 0, "", -1}, "cannot open the file again to read it");
                std::map<std::string, MatVarPtr> ownHeaders;
                while (MatVarPtr var{Mat_VarReadNextInfo(own.get())})
                    if (var->name && markers.count(var->name))
                        ownHeaders[var->name] = std::move(var);
                readRange(own.get(), ownHeaders, static_cast<size_t>(t),
                          static_cast<size_t>(threads));
            } catch (...) {
                failures[t] = std::current_exception();
            }
        });
    try {
        readRange(mat.get(), headers, 0, static_cast<size_t>(threads));
    } catch (...) {
        failures[0] = std::current_exception();
    }
    for (std::thread& helper : helpers) helper.join();
    for (const std::exception_ptr& failure : failures)
        if (failure) std::rethrow_exception(failure);
    for (size_t k = 0; k < names.size(); ++k) trial.addMarker(names[k], std::move(positions[k]));
    return trial;
}

}  // namespace jointkin
