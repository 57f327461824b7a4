// Builds the seed corpora and dictionaries of the fuzz targets at run time,
// so no binary seed is committed:
//   make_seeds SOURCE_DIR OUT_DIR
// reads the sample files of SOURCE_DIR (tests/data/c3d/, examples/, models/,
// config/),
// writes OUT_DIR/seeds/<target>/ (copies of the sample files plus small
// variants made with the library's and matio's writers), OUT_DIR/<target>.dict
// (libFuzzer dictionaries), and empty OUT_DIR/smoke/<target>/ folders for the
// short ctest runs. Existing seeds and smoke folders are replaced.
#include <matio.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "jointkin/c3d_reader.h"
#include "jointkin/c3d_writer.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kTargets = {"c3d", "trc", "csv", "mat", "model_xml", "setup_xml"};

std::string lowerCase(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
}

/// Regular files in `dir` (and, with `recurse`, below) whose extension is `ext`, any case.
std::vector<fs::path> findFiles(const fs::path& dir, const std::string& ext, bool recurse) {
    std::vector<fs::path> files;
    if (!fs::is_directory(dir)) return files;
    const auto consider = [&](const fs::directory_entry& entry) {
        if (entry.is_regular_file() && lowerCase(entry.path().extension().string()) == ext)
            files.push_back(entry.path());
    };
    if (recurse)
        for (const auto& entry : fs::recursive_directory_iterator(dir)) consider(entry);
    else
        for (const auto& entry : fs::directory_iterator(dir)) consider(entry);
    std::sort(files.begin(), files.end());
    return files;
}

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

void writeFile(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

/// A libFuzzer dictionary: one quoted token per line, bytes outside
/// printable ASCII as \xHH.
void writeDictionary(const fs::path& path, const std::set<std::string>& tokens) {
    std::ostringstream out;
    for (const std::string& token : tokens) {
        out << '"';
        for (char c : token) {
            const auto byte = static_cast<unsigned char>(c);
            if (c == '"' || c == '\\') {
                out << '\\' << c;
            } else if (byte < 0x20 || byte > 0x7e) {
                char hex[5];
                std::snprintf(hex, sizeof hex, "\\x%02X", byte);
                out << hex;
            } else {
                out << c;
            }
        }
        out << "\"\n";
    }
    writeFile(path, out.str());
}

/// The first `frames` frames of a C3D file, written as an Intel float file.
void writeSmallC3d(const fs::path& from, const fs::path& to, int frames) {
    jointkin::C3dFile file = jointkin::readC3dFile(from.string());
    frames = static_cast<int>(std::min<long>(frames, file.frameCount()));
    file.lastFrame = file.firstFrame + frames - 1;
    for (auto& p : file.points) p = Eigen::Matrix3Xd(p.leftCols(frames));
    for (auto& r : file.residuals) r = Eigen::RowVectorXd(r.leftCols(frames));
    const int perFrame = file.analogSamplesPerFrame();
    if (file.analog.size() > 0)
        file.analog = Eigen::MatrixXd(file.analog.leftCols(std::min<Eigen::Index>(
            file.analog.cols(), static_cast<Eigen::Index>(perFrame) * frames)));
    jointkin::writeC3dFile(to.string(), file);
}

/// The first `frames` frames of a C3D file in its own format (processor,
/// integer or float): header word 5 and POINT:FRAMES rewritten, the data cut
/// after the last frame. Returns false, writing nothing, when the result does
/// not read back with `frames` frames (a layout this simple edit cannot keep).
bool writeTrimmedC3d(const fs::path& from, const fs::path& to, int frames) {
    const jointkin::C3dFile file = jointkin::readC3dFile(from.string());
    frames = static_cast<int>(std::min<long>(frames, file.frameCount()));
    std::string bytes = readFile(from);
    const bool bigEndian = file.processor == jointkin::C3dProcessor::Mips;
    const auto getWord = [&](std::size_t at) {
        const unsigned first = static_cast<unsigned char>(bytes[at]),
                       second = static_cast<unsigned char>(bytes[at + 1]);
        return static_cast<std::size_t>(bigEndian ? first << 8 | second : second << 8 | first);
    };
    const auto putWord = [&](std::size_t at, unsigned value) {
        const char low = static_cast<char>(value & 0xffu), high = static_cast<char>(value >> 8);
        bytes[at] = bigEndian ? high : low;
        bytes[at + 1] = bigEndian ? low : high;
    };
    putWord(8, static_cast<unsigned>(file.firstFrame + frames - 1));  // header word 5
    if (const jointkin::C3dParameter* p = file.findParameter("POINT", "FRAMES")) {
        if (p->type != 2) return false;
        putWord(p->dataOffset, static_cast<unsigned>(frames));
    }
    // Header words 2, 3 and 9: points, analog values per frame, data block.
    const std::size_t valueBytes = file.isFloat ? 4 : 2;
    const std::size_t frameBytes = (4 * getWord(2) + getWord(4)) * valueBytes;
    const std::size_t end = (getWord(16) - 1) * 512 + static_cast<std::size_t>(frames) * frameBytes;
    if (end > bytes.size()) return false;
    bytes.resize(end);
    writeFile(to, bytes);
    try {
        if (jointkin::readC3dFile(to.string()).frameCount() == frames) return true;
    } catch (const jointkin::Error&) {
    }
    fs::remove(to);
    return false;
}

/// The first `frames` data rows of a TRC file, with NumFrames and
/// OrigNumFrames (header line 3, fields 3 and 8) set to match.
std::string makeSmallTrc(const std::string& text, int frames) {
    std::istringstream in(text);
    std::ostringstream out;
    std::string line;
    int lineNumber = 0, dataRows = 0;
    bool inData = false;
    while (std::getline(in, line)) {
        ++lineNumber;
        if (lineNumber == 3) {
            std::vector<std::string> fields;
            std::istringstream split(line);
            for (std::string f; std::getline(split, f, '\t');) fields.push_back(f);
            for (std::size_t i : {std::size_t{2}, std::size_t{7}})
                if (i < fields.size()) fields[i] = std::to_string(frames);
            line.clear();
            for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "\t" : "") + fields[i];
        }
        if (lineNumber > 5 && !line.empty() && line != "\r") inData = true;
        if (inData && ++dataRows > frames) break;
        out << line << '\n';
    }
    return out.str();
}

/// A small .mat file (three frames of two markers, time and units) in the
/// given version: v7.3 goes through HDF5, v5 optionally compressed.
void writeSmallMat(const fs::path& path, mat_ft version, matio_compression compression) {
    mat_t* mat = Mat_CreateVer(path.string().c_str(), nullptr, version);
    if (!mat) throw std::runtime_error("matio cannot create " + path.string());
    double t1[9] = {263.9, 263.8, 263.7, 520.7, 520.5, 520.3, 708.1, 708.1, 708.2};
    double s1[9] = {270.4, std::nan(""), 270.2, 522.8, std::nan(""), 522.4, 322.9, 322.9, 323.0};
    double time[3] = {0, 0.01, 0.02};
    char units[2] = {'m', 'm'};
    std::size_t dims3x3[2] = {3, 3}, dims3x1[2] = {3, 1}, dims1x2[2] = {1, 2};
    matvar_t* vars[4] = {
        Mat_VarCreate("T1", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims3x3, t1, 0),
        Mat_VarCreate("S1", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims3x3, s1, 0),
        Mat_VarCreate("time", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims3x1, time, 0),
        Mat_VarCreate("units", MAT_C_CHAR, MAT_T_UINT8, 2, dims1x2, units, 0),
    };
    for (matvar_t* var : vars) {
        if (!var || Mat_VarWrite(mat, var, compression) != 0)
            throw std::runtime_error("matio cannot write " + path.string());
        Mat_VarFree(var);
    }
    Mat_Close(mat);
}

/// The small trial plus a variable `__meta` that readMatTrial ignores by
/// name but matio still parses: a struct holding a char array, a cell (char,
/// 2x2 double, 0x0 double), a logical, a sparse and a complex array, and a
/// 0x0 field. Seeds the fuzzer with nested cells, structs and sparse
/// layouts, which the plain trial lacks.
void writeNestedMat(const fs::path& path, mat_ft version, matio_compression compression) {
    writeSmallMat(path, version, compression);
    mat_t* mat = Mat_Open(path.string().c_str(), MAT_ACC_RDWR);
    if (!mat) throw std::runtime_error("matio cannot reopen " + path.string());
    std::size_t dims1x1[2] = {1, 1}, dims1x2[2] = {1, 2}, dims1x3[2] = {1, 3}, dims2x2[2] = {2, 2},
                dims3x3[2] = {3, 3};
    char subject[3] = {'s', '0', '1'};
    double block[4] = {1, 2, 3, 4};
    mat_uint8_t mask[3] = {1, 0, 1};
    double re[2] = {1, -1}, im[2] = {0.5, 2};
    mat_complex_split_t complexParts = {re, im};
    mat_uint32_t ir[2] = {0, 2}, jc[4] = {0, 1, 1, 2};
    double values[2] = {7, 9};
    mat_sparse_t sparse = {2, ir, 2, jc, 4, 2, values};

    // matio writes a malformed file for an unset cell element or field, so
    // every one is set; the empty ones are 0x0 doubles.
    std::size_t dims0x0[2] = {0, 0};
    const auto makeEmpty = [&] {
        return Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims0x0, nullptr, 0);
    };
    matvar_t* cell = Mat_VarCreate("trials", MAT_C_CELL, MAT_T_CELL, 2, dims1x3, nullptr, 0);
    Mat_VarSetCell(cell, 0,
                   Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, dims1x3, subject, 0));
    Mat_VarSetCell(cell, 1,
                   Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims2x2, block, 0));
    Mat_VarSetCell(cell, 2, makeEmpty());
    const char* fields[6] = {"subject", "trials", "mask", "sp", "z", "none"};
    matvar_t* meta = Mat_VarCreateStruct("__meta", 2, dims1x1, fields, 6);
    Mat_VarSetStructFieldByName(
        meta, "subject", 0,
        Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, dims1x3, subject, 0));
    Mat_VarSetStructFieldByName(meta, "trials", 0, cell);
    Mat_VarSetStructFieldByName(
        meta, "mask", 0,
        Mat_VarCreate(nullptr, MAT_C_UINT8, MAT_T_UINT8, 2, dims1x3, mask, MAT_F_LOGICAL));
    Mat_VarSetStructFieldByName(
        meta, "sp", 0, Mat_VarCreate(nullptr, MAT_C_SPARSE, MAT_T_DOUBLE, 2, dims3x3, &sparse, 0));
    Mat_VarSetStructFieldByName(meta, "z", 0,
                                Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims1x2,
                                              &complexParts, MAT_F_COMPLEX));
    Mat_VarSetStructFieldByName(meta, "none", 0, makeEmpty());
    if (Mat_VarWrite(mat, meta, compression) != 0)
        throw std::runtime_error("matio cannot write __meta to " + path.string());
    Mat_VarFree(meta);
    Mat_Close(mat);
}

/// Element and attribute names of the model files, for the XML dictionary.
std::set<std::string> findXmlTokens(const std::vector<fs::path>& files) {
    std::set<std::string> tokens = {"<?xml version=\"1.0\"?>",
                                    "<!--",
                                    "-->",
                                    "/>",
                                    "</",
                                    "=\"",
                                    "file=\"",
                                    "<![CDATA[",
                                    "&amp;",
                                    "&#x"};
    const std::regex element("<([A-Za-z_][A-Za-z0-9_]*)"),
        attribute(" ([A-Za-z_][A-Za-z0-9_]*)=\"");
    for (const fs::path& path : files) {
        const std::string text = readFile(path);
        for (auto it = std::sregex_iterator(text.begin(), text.end(), element);
             it != std::sregex_iterator(); ++it) {
            tokens.insert("<" + (*it)[1].str());
            tokens.insert("</" + (*it)[1].str() + ">");
        }
        for (auto it = std::sregex_iterator(text.begin(), text.end(), attribute);
             it != std::sregex_iterator(); ++it)
            tokens.insert(" " + (*it)[1].str() + "=\"");
    }
    return tokens;
}

void makeSeeds(const fs::path& source, const fs::path& out) {
    for (const std::string& target : kTargets) {
        fs::remove_all(out / "seeds" / target);
        fs::remove_all(out / "smoke" / target);
        fs::create_directories(out / "seeds" / target);
        fs::create_directories(out / "smoke" / target);
    }
    const fs::path c3dSeeds = out / "seeds" / "c3d", trcSeeds = out / "seeds" / "trc",
                   csvSeeds = out / "seeds" / "csv", matSeeds = out / "seeds" / "mat",
                   xmlSeeds = out / "seeds" / "model_xml", setupSeeds = out / "seeds" / "setup_xml";

    // C3D: of every sample file (Intel, DEC, MIPS; integer and float) a
    // three-frame copy in its own format and a two-frame Intel float copy
    // written by the library, and the file itself up to 100 KB (larger ones
    // take over 100 ms per run under the sanitizers).
    const std::vector<fs::path> c3dSamples = findFiles(source / "tests/data/c3d", ".c3d", true);
    if (c3dSamples.empty())
        throw std::runtime_error("no C3D sample files under " +
                                 (source / "tests/data/c3d").string());
    for (const fs::path& file : c3dSamples) {
        const std::string name =
            file.parent_path().filename().string() + "_" + file.filename().string();
        if (fs::file_size(file) <= 100 * 1024) fs::copy_file(file, c3dSeeds / name);
        if (!writeTrimmedC3d(file, c3dSeeds / ("trimmed_" + name), 3))
            std::cerr << "make_seeds: cannot trim " << file << "\n";
        writeSmallC3d(file, c3dSeeds / ("small_" + name), 2);
    }

    // TRC: the example and a three-frame copy; CSV: the same trial through
    // the library's CSV writer, and a few hand-made files.
    for (const fs::path& file : findFiles(source / "examples", ".trc", false)) {
        fs::copy_file(file, trcSeeds / file.filename());
        const fs::path small = trcSeeds / ("small_" + file.filename().string());
        writeFile(small, makeSmallTrc(readFile(file), 3));
        const jointkin::MarkerTrial trial = jointkin::readTrcTrial(small.string(), {});
        jointkin::writeTrialCsv(trial, (csvSeeds / (file.stem().string() + ".csv")).string());
    }
    writeFile(csvSeeds / "quoted_bom.csv",
              "\xEF\xBB\xBF\"time\",\"T1_X\",\"T1_Y\",\"T1_Z\"\r\n0,1.5,2,3\r\n0.01,,NaN,3\r\n");
    writeFile(csvSeeds / "two_markers.csv",
              "time,a_x,a_y,a_z,B_X,B_Y,B_Z\n0,1,2,3,4,5,6\n0.5,1e3,-2.5e-3,0,nan,5,6\n");

    // MAT: the examples, and small v5 (plain, compressed) and v7.3 files,
    // without and with nested arrays.
    for (const fs::path& file : findFiles(source / "examples", ".mat", false))
        fs::copy_file(file, matSeeds / file.filename());
    writeSmallMat(matSeeds / "small_v5.mat", MAT_FT_MAT5, MAT_COMPRESSION_NONE);
    writeSmallMat(matSeeds / "small_v5_zlib.mat", MAT_FT_MAT5, MAT_COMPRESSION_ZLIB);
    writeSmallMat(matSeeds / "small_v73.mat", MAT_FT_MAT73, MAT_COMPRESSION_NONE);
    writeNestedMat(matSeeds / "nested_v5.mat", MAT_FT_MAT5, MAT_COMPRESSION_NONE);
    writeNestedMat(matSeeds / "nested_v5_zlib.mat", MAT_FT_MAT5, MAT_COMPRESSION_ZLIB);
    writeNestedMat(matSeeds / "nested_v73.mat", MAT_FT_MAT73, MAT_COMPRESSION_NONE);

    // Model XML: the bundled models and their names as a dictionary.
    const std::vector<fs::path> models = findFiles(source / "models", ".xml", false);
    for (const fs::path& file : models) fs::copy_file(file, xmlSeeds / file.filename());
    writeDictionary(out / "model_xml.dict", findXmlTokens(models));

    // Setup XML: the bundled setups, and their names as a dictionary.
    const std::vector<fs::path> setups = findFiles(source / "config", ".xml", false);
    for (const fs::path& file : setups) fs::copy_file(file, setupSeeds / file.filename());
    writeDictionary(out / "setup_xml.dict", findXmlTokens(setups));

    writeDictionary(out / "c3d.dict", {"POINT",
                                       "ANALOG",
                                       "EVENT",
                                       "FORCE_PLATFORM",
                                       "SUBJECTS",
                                       "TRIAL",
                                       "LABELS",
                                       "LABELS2",
                                       "DESCRIPTIONS",
                                       "USED",
                                       "SCALE",
                                       "RATE",
                                       "UNITS",
                                       "FRAMES",
                                       "DATA_START",
                                       "GEN_SCALE",
                                       "OFFSET",
                                       "CONTEXTS",
                                       "TIMES",
                                       "ICON_IDS",
                                       "GENERIC_FLAGS",
                                       "ACTUAL_START_FIELD",
                                       "ACTUAL_END_FIELD",
                                       "mm",
                                       "m",
                                       std::string("\x01\x50", 2),
                                       std::string("\x39\x30", 2),
                                       "\x54",
                                       "\x55",
                                       "\x56"});
    writeDictionary(out / "trc.dict", {"PathFileType",
                                       "(X/Y/Z)",
                                       "DataRate",
                                       "CameraRate",
                                       "NumFrames",
                                       "NumMarkers",
                                       "Units",
                                       "OrigDataRate",
                                       "OrigDataStartFrame",
                                       "OrigNumFrames",
                                       "Frame#",
                                       "Time",
                                       "X1",
                                       "Y1",
                                       "Z1",
                                       "mm",
                                       "cm",
                                       "m",
                                       "NaN",
                                       "\t\t",
                                       "\r\n"});
    writeDictionary(
        out / "mat.dict",
        {"MATLAB 5.0 MAT-file", std::string("\x00\x01IM", 4), std::string("\x01\x00MI", 4),
         std::string("\x89HDF\r\n\x1a\n", 8), "time", "units", "mm", "cm", "m", "MATLAB_class",
         "double", "char",
         // v5 tags: miMATRIX, array flags, dimensions, packed field name
         // length, miCOMPRESSED and a zlib header.
         std::string("\x0e\x00\x00\x00", 4), std::string("\x06\x00\x00\x00\x08\x00\x00\x00", 8),
         std::string("\x05\x00\x00\x00\x08\x00\x00\x00", 8), std::string("\x05\x00\x04\x00", 4),
         std::string("\x0f\x00\x00\x00", 4), "\x78\x9c"});
    writeDictionary(out / "csv.dict", {"time", "_X", "_Y", "_Z", "_x", ",", ",,", "\"", "\"\"",
                                       "NaN", "-nan", "\r\n", "\xEF\xBB\xBF", "1e308", "-0"});
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: make_seeds SOURCE_DIR OUT_DIR\n";
        return 2;
    }
    try {
        makeSeeds(argv[1], argv[2]);
    } catch (const std::exception& e) {
        std::cerr << "make_seeds: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
