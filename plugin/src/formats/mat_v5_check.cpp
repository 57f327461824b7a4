// Walks a v5 MAT file's element tree as matio 1.5.23 parses it, before matio
// sees the file (see mat_v5_check.h).
//
// Layout (MathWorks "MAT-File Format", chapter 1): a 128-byte header, then
// data elements, each an 8-byte tag (type, byte count) and its bytes. A tag
// whose upper 16 bits are non-zero is a "small" element: those bits are the
// byte count (at most 4) and the data sit in the tag's second word. Inside an
// array element (miMATRIX) every sub-element is padded to 8 bytes. A
// miCOMPRESSED element holds a zlib stream that inflates to one miMATRIX
// element. Where the specification and matio's reader differ, this file
// follows matio, because matio is what reads the file afterwards:
//   - top-level elements follow each other without padding, and matio stops
//     at the first one that is neither miMATRIX nor miCOMPRESSED;
//   - cell elements and struct fields are miMATRIX elements matio steps over
//     by their byte count, also without padding; one of 0 bytes is empty;
//   - a struct field's own name tag is read as 8 bytes and its data never
//     skipped, so a field must not carry a name longer than 4 bytes;
//   - the field-name length must be a small miINT32 element, the field names
//     a miINT8 element whose size is a multiple of that length.
// Anything else that would make matio read one header as another is refused.
#include "formats/mat_v5_check.h"

#include <zlib.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "support/input_file.h"

namespace jointkin {
namespace {

// matio's compressed reader keeps at most 13 dimensions in its tag buffer
// and loses its place in the stream beyond that.
constexpr std::uint64_t kMaxRank = 13;
constexpr int kMaxDepth = 32;
// matio keeps a header (and, compressed, a copy of the inflate state) per
// nested array and parses them all again for each variable looked up by name.
constexpr std::uint64_t kMaxNestedArrays = 10000;
constexpr std::size_t kInflateBufferBytes = 64 * 1024;
// Uncompressed headers are read through a small window, so a large data
// block is seeked over rather than read.
constexpr std::size_t kFileWindowBytes = 4096;

constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

// Bytes per value of a numeric data type; 0 for any other type.
std::uint64_t getValueSize(std::uint32_t type) {
    switch (type) {
        case miINT8:
        case miUINT8:
            return 1;
        case miINT16:
        case miUINT16:
            return 2;
        case miINT32:
        case miUINT32:
        case miSINGLE:
            return 4;
        case miDOUBLE:
        case miINT64:
        case miUINT64:
            return 8;
        default:
            return 0;
    }
}

std::string getTypeName(std::uint32_t type) {
    static const char* const names[] = {
        "type 0",   "miINT8",       "miUINT8",  "miINT16", "miUINT16", "miINT32", "miUINT32",
        "miSINGLE", "type 8",       "miDOUBLE", "type 10", "type 11",  "miINT64", "miUINT64",
        "miMATRIX", "miCOMPRESSED", "miUTF8",   "miUTF16", "miUTF32"};
    if (type < sizeof(names) / sizeof(names[0])) return names[type];
    return "type " + std::to_string(type);
}

std::string getClassName(std::uint32_t arrayClass) {
    static const char* const names[] = {
        "0 (none)",
        "cell",
        "struct",
        "object",
        "char",
        "sparse",
        "double",
        "single",
        "int8",
        "uint8",
        "int16",
        "uint16",
        "int32",
        "uint32",
        "int64",
        "uint64",
        "function handle",
        "opaque (a MATLAB object such as string, table or datetime)"};
    if (arrayClass < sizeof(names) / sizeof(names[0])) return names[arrayClass];
    return std::to_string(arrayClass) + " (unknown)";
}

std::uint64_t multiplySaturated(std::uint64_t a, std::uint64_t b) {
    if (a == 0 || b == 0) return 0;
    return a > kSaturated / b ? kSaturated : a * b;
}

std::string formatCount(std::uint64_t n) {
    return n == kSaturated ? "more than 2^64" : std::to_string(n);
}

// A 32-bit word of a file written little-endian, or big-endian if `swapped`.
std::uint32_t read32(const unsigned char* b, bool swapped) {
    return swapped ? (std::uint32_t{b[0]} << 24 | std::uint32_t{b[1]} << 16 |
                      std::uint32_t{b[2]} << 8 | b[3])
                   : (std::uint32_t{b[3]} << 24 | std::uint32_t{b[2]} << 16 |
                      std::uint32_t{b[1]} << 8 | b[0]);
}

// Bytes of padding after `bytes` of data, to the next multiple of 8.
std::uint64_t calcPadding(std::uint64_t bytes) {
    return (8 - bytes % 8) % 8;
}

// A forward-only byte source: a region of the file, or the inflated bytes of
// a compressed element.
class ElementStream {
  public:
    virtual ~ElementStream() = default;
    /// Reads exactly `n` bytes into `out`; false if the source ends first.
    virtual bool read(unsigned char* out, std::size_t n) = 0;
    /// Steps over `n` bytes; false if the source ends first.
    virtual bool skip(std::uint64_t n) = 0;
    /// Why the last read or skip failed.
    virtual std::string describeFailure() const = 0;
};

// The file's bytes as the check reads them: through a stream, or straight
// from a copy of the file already in memory (a buffer or a mapping).
class FileBytes {
  public:
    explicit FileBytes(std::ifstream& in) : in_(&in) {}
    FileBytes(const unsigned char* data, std::uint64_t size) : data_(data), size_(size) {}

    /// The bytes in memory, or nullptr when they are read through a stream.
    const unsigned char* getData() const { return data_; }

    /// Bytes [pos, pos + n) into `out`; false if they cannot all be read.
    bool read(std::uint64_t pos, unsigned char* out, std::size_t n) {
        if (data_) {
            if (pos > size_ || n > size_ - pos) return false;
            std::copy_n(data_ + pos, n, out);
            return true;
        }
        in_->clear();
        in_->seekg(static_cast<std::streamoff>(pos));
        in_->read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
        const bool ok = static_cast<bool>(*in_);
        in_->clear();
        return ok;
    }

  private:
    std::ifstream* in_ = nullptr;
    const unsigned char* data_ = nullptr;
    std::uint64_t size_ = 0;
};

// One window of the file, shared by the whole check: the element walk reads
// headers at increasing offsets, so consecutive headers (every header of a
// small file) cost one read, and a skipped data block none. A window per
// element, and a seek and read for each top-level tag, cost a static trial
// of 1.3 KB about 40 system calls.
class FileWindow {
  public:
    explicit FileWindow(FileBytes& bytes)
        : bytes_(bytes), window_(bytes.getData() ? 0 : kFileWindowBytes) {}

    // Bytes [pos, pos + n) of the file into `out`; false if they cannot be read.
    bool read(std::uint64_t pos, unsigned char* out, std::size_t n, std::uint64_t end) {
        if (bytes_.getData()) return n <= end - pos && bytes_.read(pos, out, n);
        while (n > 0) {
            if (pos < windowBegin_ || pos >= windowBegin_ + windowSize_) {
                if (!fill(pos, end)) return false;
            }
            const auto offset = static_cast<std::size_t>(pos - windowBegin_);
            const std::size_t step = std::min(n, windowSize_ - offset);
            std::copy_n(window_.data() + offset, step, out);
            out += step;
            n -= step;
            pos += step;
        }
        return true;
    }

  private:
    // The window from `pos`, up to `end` (the end of what may be read there).
    bool fill(std::uint64_t pos, std::uint64_t end) {
        windowBegin_ = pos;
        windowSize_ = static_cast<std::size_t>(std::min<std::uint64_t>(window_.size(), end - pos));
        if (!bytes_.read(pos, window_.data(), windowSize_)) {
            windowSize_ = 0;
            return false;
        }
        return true;
    }

    FileBytes& bytes_;
    std::vector<unsigned char> window_;
    std::uint64_t windowBegin_ = 0;
    std::size_t windowSize_ = 0;
};

// Bytes [begin, end) of the file, read through the check's window.
class FileStream : public ElementStream {
  public:
    FileStream(FileWindow& window, std::uint64_t begin, std::uint64_t end)
        : window_(window), pos_(begin), end_(end) {}

    bool read(unsigned char* out, std::size_t n) override {
        if (n > end_ - pos_ || !window_.read(pos_, out, n, end_)) return false;
        pos_ += n;
        return true;
    }
    bool skip(std::uint64_t n) override {
        if (n > end_ - pos_) return false;
        pos_ += n;
        return true;
    }
    std::string describeFailure() const override { return "the file cannot be read there"; }

  private:
    FileWindow& window_;
    std::uint64_t pos_, end_;
};

// The inflated bytes of the zlib stream in file bytes [begin, end). Holds one
// input buffer and one scratch buffer for skipping; nothing else is kept.
// The check stops at the size the array element declares, before the
// stream's Adler-32 trailer, so the 2-byte zlib header (RFC 1950) is checked
// here and the deflate data inflated raw, without computing a checksum that
// would never be compared.
class InflateStream : public ElementStream {
  public:
    InflateStream(FileBytes& bytes, std::uint64_t begin, std::uint64_t end)
        : bytes_(bytes),
          filePos_(begin),
          fileEnd_(end),
          input_(kInflateBufferBytes),
          scratch_(kInflateBufferBytes) {
        unsigned char header[2] = {0, 0};
        const bool read = end - begin >= 2 && bytes_.read(begin, header, 2);
        // Deflate, a window of at most 32 KiB, a valid check value, no preset
        // dictionary.
        const bool isZlib = read && (header[0] & 0x0f) == 8 && (header[0] >> 4) <= 7 &&
                            (header[0] << 8 | header[1]) % 31 == 0 && (header[1] & 0x20) == 0;
        if (!isZlib) {
            failure_ = "the compressed data do not start with a zlib header";
            return;
        }
        filePos_ += 2;
        started_ = inflateInit2(&z_, -MAX_WBITS) == Z_OK;
        if (!started_) failure_ = "zlib cannot start inflating";
    }
    ~InflateStream() override {
        if (started_) inflateEnd(&z_);
    }
    InflateStream(const InflateStream&) = delete;
    InflateStream& operator=(const InflateStream&) = delete;

    bool read(unsigned char* out, std::size_t n) override {
        while (n > 0) {
            const std::size_t step = std::min(n, kInflateBufferBytes);
            if (!inflateInto(out, step)) return false;
            out += step;
            n -= step;
        }
        return true;
    }
    bool skip(std::uint64_t n) override {
        while (n > 0) {
            const auto step = static_cast<std::size_t>(std::min<std::uint64_t>(n, scratch_.size()));
            if (!inflateInto(scratch_.data(), step)) return false;
            n -= step;
        }
        return true;
    }
    std::string describeFailure() const override { return failure_; }

  private:
    // Inflates exactly `n` (at most kInflateBufferBytes) bytes into `out`.
    bool inflateInto(unsigned char* out, std::size_t n) {
        if (!started_) return false;
        z_.next_out = out;
        z_.avail_out = static_cast<uInt>(n);
        while (z_.avail_out > 0) {
            if (ended_) {
                failure_ = "the compressed stream ends after " + std::to_string(produced_) +
                           " decompressed bytes";
                return false;
            }
            if (z_.avail_in == 0) {
                if (filePos_ >= fileEnd_) {
                    failure_ = "the compressed data are cut off after " +
                               std::to_string(produced_) + " decompressed bytes";
                    return false;
                }
                const auto chunk = static_cast<std::size_t>(
                    std::min<std::uint64_t>(input_.size(), fileEnd_ - filePos_));
                if (!bytes_.read(filePos_, input_.data(), chunk)) {
                    failure_ = "the file cannot be read there";
                    return false;
                }
                filePos_ += chunk;
                z_.next_in = input_.data();
                z_.avail_in = static_cast<uInt>(chunk);
            }
            const uInt before = z_.avail_out;
            const int status = inflate(&z_, Z_NO_FLUSH);
            produced_ += before - z_.avail_out;
            if (status == Z_STREAM_END) {
                ended_ = true;
            } else if (status != Z_OK && !(status == Z_BUF_ERROR && z_.avail_in == 0)) {
                failure_ = std::string("the compressed data are corrupt (zlib: ") +
                           (z_.msg ? z_.msg : zError(status)) + ")";
                return false;
            }
        }
        return true;
    }

    FileBytes& bytes_;
    std::uint64_t filePos_, fileEnd_;
    std::vector<unsigned char> input_, scratch_;
    z_stream z_{};
    bool started_ = false, ended_ = false;
    std::uint64_t produced_ = 0;
    std::string failure_;
};

// One data element's tag.
struct Tag {
    std::uint32_t type = 0;
    std::uint64_t bytes = 0;  ///< data bytes, without padding
    bool isSmall = false;     ///< data packed in the tag's second word
    unsigned char packed[4] = {0, 0, 0, 0};
};

std::string describeTag(const Tag& tag) {
    return getTypeName(tag.type) + " of " + std::to_string(tag.bytes) + " bytes" +
           (tag.isSmall ? " (packed in its tag)" : "");
}

// How an array element is reached, which decides how matio reads its name.
enum class Role { Variable, CellElement, Field };

// Checks the elements of one v5 file. Each check*() consumes exactly the
// bytes it is given from its stream, or throws.
class LayoutChecker {
  public:
    LayoutChecker(std::string path, bool swapped) : path_(std::move(path)), swapped_(swapped) {}

    // Checks one top-level data element: its tag at `offset`, `bytes` bytes.
    void checkTopLevel(FileBytes& file, FileWindow& window, std::uint64_t offset,
                       std::uint32_t type, std::uint64_t bytes) {
        const std::uint64_t begin = offset + 8, end = begin + bytes;
        if (type == miMATRIX) {
            location_ = "data element at byte " + std::to_string(offset);
            compressed_ = false;
            if (bytes == 0) fail("", "an empty array element at the top level: corrupt");
            FileStream stream(window, begin, end);
            checkArray(stream, bytes, Role::Variable, "", 0);
            return;
        }
        assert(type == miCOMPRESSED);
        location_ = "compressed data element at byte " + std::to_string(offset);
        compressed_ = true;
        InflateStream stream(file, begin, end);
        std::uint64_t left = kSaturated;
        const Tag inner = readTag(stream, left, "", "array element");
        if (inner.isSmall || inner.type != miMATRIX)
            fail("", "the compressed data hold " + describeTag(inner) +
                         ", not an array element (miMATRIX): corrupt");
        // zlib cannot expand data by more than about 1032 times; refuse a
        // larger claim before inflating anything.
        if (inner.bytes > 1032 * bytes + 64)
            fail("", "a compressed variable of " + std::to_string(bytes) + " bytes claims " +
                         std::to_string(inner.bytes) + " bytes uncompressed: corrupt");
        if (inner.bytes == 0) fail("", "an empty array element at the top level: corrupt");
        checkArray(stream, inner.bytes, Role::Variable, "", 0);
    }

  private:
    [[noreturn]] void fail(const std::string& name, const std::string& what) const {
        const std::string item =
            name.empty() ? location_ : "variable '" + name + "' (" + location_ + ")";
        throw Error({path_, 0, item, -1}, what);
    }
    [[noreturn]] void failStream(const ElementStream& in, const std::string& name,
                                 const std::string& part) const {
        fail(name,
             "cannot read the " + part + ": " + in.describeFailure() + ": truncated or corrupt");
    }

    std::uint32_t get32(const unsigned char* b) const { return read32(b, swapped_); }

    void readBytes(ElementStream& in, std::uint64_t& left, unsigned char* out, std::size_t n,
                   const std::string& name, const std::string& part) const {
        assert(n <= left);
        if (!in.read(out, n)) failStream(in, name, part);
        left -= n;
    }
    void skipBytes(ElementStream& in, std::uint64_t& left, std::uint64_t n, const std::string& name,
                   const std::string& part) const {
        assert(n <= left);
        if (!in.skip(n)) failStream(in, name, part);
        left -= n;
    }

    // Reads the tag of the next sub-element of an array element with `left`
    // bytes left; its data must fit in what is left after the tag.
    Tag readTag(ElementStream& in, std::uint64_t& left, const std::string& name,
                const std::string& part) const {
        if (left < 8)
            fail(name, "expected the " + part + ", but the array element ends " +
                           (left == 0 ? "there" : std::to_string(left) + " bytes later") +
                           ": corrupt");
        unsigned char raw[8];
        readBytes(in, left, raw, 8, name, part);
        Tag tag;
        const std::uint32_t first = get32(raw);
        if ((first >> 16) != 0) {
            tag.isSmall = true;
            tag.type = first & 0xffff;
            tag.bytes = first >> 16;
            std::copy_n(raw + 4, 4, tag.packed);
            if (tag.bytes > 4)
                fail(name, "the " + part + " is a small data element claiming " +
                               std::to_string(tag.bytes) + " bytes; at most 4 fit: corrupt");
        } else {
            tag.type = first;
            tag.bytes = get32(raw + 4);
            if (tag.bytes > left)
                fail(name, "the " + part + " claims " + std::to_string(tag.bytes) +
                               " bytes, but its array element has only " + std::to_string(left) +
                               " left: corrupt");
        }
        return tag;
    }

    // Steps over a sub-element's data and padding (padding the parent cuts
    // short is not required).
    void skipData(ElementStream& in, std::uint64_t& left, const Tag& tag, const std::string& name,
                  const std::string& part) const {
        if (tag.isSmall) return;
        skipBytes(in, left, std::min(left, tag.bytes + calcPadding(tag.bytes)), name, part);
    }

    // The text of a miINT8 name sub-element; at most 64 characters are kept.
    std::string readText(ElementStream& in, std::uint64_t& left, const Tag& tag,
                         const std::string& name, const std::string& part) const {
        if (tag.isSmall) {
            return std::string(reinterpret_cast<const char*>(tag.packed),
                               static_cast<std::size_t>(tag.bytes));
        }
        const auto kept = static_cast<std::size_t>(std::min<std::uint64_t>(tag.bytes, 64));
        std::string text(kept, '\0');
        readBytes(in, left, reinterpret_cast<unsigned char*>(text.data()), kept, name, part);
        skipBytes(in, left, std::min(left, tag.bytes - kept + calcPadding(tag.bytes)), name, part);
        return text;
    }

    // Checks the contents (after the tag) of one miMATRIX element of `bytes`
    // bytes. `name` is the MATLAB path of the array ("c{2}.f"); a variable's
    // is read from its own name sub-element.
    void checkArray(ElementStream& in, std::uint64_t bytes, Role role, std::string name,
                    int depth) {
        std::uint64_t left = bytes;

        const Tag flagsTag = readTag(in, left, name, "array flags element");
        // matio's uncompressed top-level reader also takes miINT32 flags.
        const bool flagsTypeOk =
            flagsTag.type == miUINT32 ||
            (flagsTag.type == miINT32 && role == Role::Variable && !compressed_);
        if (flagsTag.isSmall || !flagsTypeOk || flagsTag.bytes != 8)
            fail(name, "the array flags element must be miUINT32 with 8 bytes, got " +
                           describeTag(flagsTag) + ": corrupt");
        unsigned char flagBytes[8];
        readBytes(in, left, flagBytes, 8, name, "array flags element");
        const std::uint32_t flags = get32(flagBytes);
        const std::uint32_t arrayClass = flags & 0xff;
        const bool isComplex = (flags & kComplexFlag) != 0;
        // An opaque array has no dimensions sub-element; matio mistakes its
        // name for one when it is not compressed.
        if (arrayClass == mxOPAQUE)
            fail(name, "class " + getClassName(arrayClass) +
                           " is not supported: jointkin reads numeric, logical, char, sparse, "
                           "cell and struct arrays");

        const Tag dimsTag = readTag(in, left, name, "dimensions element");
        if (dimsTag.isSmall || dimsTag.type != miINT32 || dimsTag.bytes % 4 != 0)
            fail(name, "the dimensions element must be miINT32 with 4 bytes per dimension, got " +
                           describeTag(dimsTag) + ": corrupt");
        const std::uint64_t rank = dimsTag.bytes / 4;
        if (rank < 2 || rank > kMaxRank)
            fail(name, "has " + std::to_string(rank) +
                           " dimensions; expected 2 to 13 (matio reads at most 13)");
        unsigned char dimBytes[4 * kMaxRank];
        readBytes(in, left, dimBytes, static_cast<std::size_t>(dimsTag.bytes), name,
                  "dimensions element");
        skipBytes(in, left, std::min(left, calcPadding(dimsTag.bytes)), name, "dimensions element");
        std::vector<std::uint64_t> dims;
        std::string shape;
        std::uint64_t count = 1;
        bool negative = false;
        for (std::uint64_t i = 0; i < rank; ++i) {
            const auto dim = static_cast<std::int32_t>(get32(dimBytes + 4 * i));
            shape += (i > 0 ? "x" : "") + std::to_string(dim);
            negative = negative || dim < 0;
            dims.push_back(dim < 0 ? 0 : static_cast<std::uint64_t>(dim));
            count = multiplySaturated(count, dims.back());
        }
        // Every dimension is at least 0, so a zero anywhere makes the product 0.
        if (std::find(dims.begin(), dims.end(), 0) != dims.end()) count = 0;

        const Tag nameTag = readTag(in, left, name, "name element");
        if (nameTag.type != miINT8)
            fail(name,
                 "the name element must be miINT8, got " + describeTag(nameTag) + ": corrupt");
        if (role == Role::Field && !nameTag.isSmall && nameTag.bytes > 0)
            fail(name, "a struct field's array element carries a name of " +
                           std::to_string(nameTag.bytes) +
                           " bytes; expected none (matio would misread the field): corrupt");
        const std::string ownName = readText(in, left, nameTag, name, "name element");
        if (role == Role::Variable) name = ownName.substr(0, ownName.find('\0'));

        if (negative) fail(name, "negative dimension in " + shape + ": corrupt");
        if (depth > kMaxDepth)
            fail(name, "cells and structs nested more than " + std::to_string(kMaxDepth) +
                           " levels deep are not supported");

        if (arrayClass == mxCELL) {
            checkCell(in, left, name, shape, count, depth);
        } else if (arrayClass == mxSTRUCT) {
            checkStruct(in, left, name, count, depth);
        } else if (arrayClass == mxSPARSE) {
            checkSparse(in, left, name, dims, isComplex);
        } else if (arrayClass == mxCHAR || (arrayClass >= mxDOUBLE && arrayClass <= mxUINT64)) {
            checkValues(in, left, name, arrayClass, shape, count, "real part");
            if (isComplex) checkValues(in, left, name, arrayClass, shape, count, "imaginary part");
        } else {
            fail(name, "class " + getClassName(arrayClass) +
                           " is not supported: jointkin reads numeric, logical, char, sparse, "
                           "cell and struct arrays");
        }
        // Whatever is left (padding, or bytes matio never reads) is stepped over.
        skipBytes(in, left, left, name, "end of the array element");
    }

    // The real or imaginary part of a numeric or char array: `count` values.
    void checkValues(ElementStream& in, std::uint64_t& left, const std::string& name,
                     std::uint32_t arrayClass, const std::string& shape, std::uint64_t count,
                     const std::string& part) {
        const Tag tag = readTag(in, left, name, part);
        std::uint64_t valueSize = getValueSize(tag.type);
        if (arrayClass == mxCHAR && tag.type == miUTF16) valueSize = 2;
        if (arrayClass == mxCHAR && tag.type == miUTF32) valueSize = 4;
        const bool isUtf8 = arrayClass == mxCHAR && tag.type == miUTF8;
        if (valueSize == 0 && !isUtf8)
            fail(name, "the " + part + " is " + describeTag(tag) + ", not " +
                           (arrayClass == mxCHAR ? "character" : "numeric") + " data: corrupt");
        // UTF-8 text takes 1 to 4 bytes per character; every other type a
        // fixed size per value.
        const bool fits = isUtf8 ? tag.bytes >= count && (tag.bytes + 3) / 4 <= count
                                 : tag.bytes % valueSize == 0 && tag.bytes / valueSize == count;
        if (!fits)
            fail(name, "dimensions " + shape + " need " + formatCount(count) + " values of " +
                           getTypeName(tag.type) +
                           (isUtf8 ? "" : " (" + std::to_string(valueSize) + " bytes each)") +
                           ", but the " + part + " holds " + std::to_string(tag.bytes) +
                           " bytes: corrupt");
        skipData(in, left, tag, name, part);
    }

    // ir, jc, then the real (and imaginary) values of a sparse array.
    void checkSparse(ElementStream& in, std::uint64_t& left, const std::string& name,
                     const std::vector<std::uint64_t>& dims, bool isComplex) {
        if (dims.size() != 2) fail(name, "a sparse array must have 2 dimensions: corrupt");
        const auto checkIndices = [&](const std::string& part) {
            const Tag tag = readTag(in, left, name, part);
            if ((tag.type != miINT32 && tag.type != miUINT32) || tag.bytes % 4 != 0)
                fail(name, "the " + part + " must be a miINT32 element, got " + describeTag(tag) +
                               ": corrupt");
            skipData(in, left, tag, name, part);
            return tag.bytes / 4;
        };
        checkIndices("row indices (ir)");
        const std::uint64_t columnStarts = checkIndices("column starts (jc)");
        if (columnStarts != dims[1] + 1)
            fail(name, "a sparse array with " + std::to_string(dims[1]) + " columns needs " +
                           std::to_string(dims[1] + 1) + " column starts (jc), got " +
                           std::to_string(columnStarts) + ": corrupt");
        // MATLAB labels the values of a logical sparse array miDOUBLE but
        // writes bytes, so only the type is checked, not the count.
        const auto checkSparseValues = [&](const std::string& part) {
            const Tag tag = readTag(in, left, name, part);
            const std::uint64_t valueSize = getValueSize(tag.type);
            if (valueSize == 0)
                fail(name,
                     "the " + part + " is " + describeTag(tag) + ", not numeric data: corrupt");
            skipData(in, left, tag, name, part);
            return tag.bytes / valueSize;
        };
        const std::uint64_t realCount = checkSparseValues("real part");
        if (isComplex && checkSparseValues("imaginary part") != realCount)
            fail(name,
                 "the imaginary part of a sparse array has another number of values than "
                 "the real part: corrupt");
    }

    // `count` cell elements, each a miMATRIX element (0 bytes: empty).
    void checkCell(ElementStream& in, std::uint64_t& left, const std::string& name,
                   const std::string& shape, std::uint64_t count, int depth) {
        for (std::uint64_t i = 0; i < count; ++i) {
            const std::string element = name + "{" + std::to_string(i + 1) + "}";
            if (left < 8)
                fail(name, "a " + shape + " cell array needs " + formatCount(count) +
                               " elements, but its array element ends after " + std::to_string(i) +
                               ": corrupt");
            checkNestedArray(in, left, element, Role::CellElement, depth);
        }
    }

    // Field-name length, field names, then `count` times every field.
    void checkStruct(ElementStream& in, std::uint64_t& left, const std::string& name,
                     std::uint64_t count, int depth) {
        const Tag lengthTag = readTag(in, left, name, "field name length element");
        const std::uint32_t nameLength = get32(lengthTag.packed);
        if (!lengthTag.isSmall || lengthTag.type != miINT32 || nameLength == 0)
            fail(
                name,
                "the field name length element must be a positive miINT32 packed in its tag, got " +
                    describeTag(lengthTag) + ": corrupt");
        const Tag namesTag = readTag(in, left, name, "field names element");
        if (namesTag.type != miINT8 || namesTag.bytes % nameLength != 0)
            fail(name, "the field names element must be miINT8 with " + std::to_string(nameLength) +
                           " bytes per field, got " + describeTag(namesTag) + ": corrupt");
        const std::uint64_t fieldCount = namesTag.bytes / nameLength;
        const std::vector<std::string> fieldNames =
            readFieldNames(in, left, namesTag, nameLength, fieldCount, name);
        const std::uint64_t fields = multiplySaturated(count, fieldCount);
        for (std::uint64_t i = 0; i < fields; ++i) {
            const std::uint64_t f = i % fieldCount;
            const std::string field =
                name + (count > 1 ? "(" + std::to_string(i / fieldCount + 1) + ")" : "") + "." +
                (f < fieldNames.size() ? fieldNames[f] : "<field " + std::to_string(f + 1) + ">");
            if (left < 8)
                fail(name, "the struct needs " + formatCount(fields) +
                               " field arrays, but its array element ends after " +
                               std::to_string(i) + ": corrupt");
            checkNestedArray(in, left, field, Role::Field, depth);
        }
    }

    // The names of a struct's fields, for messages: kept when they take at
    // most 64 KiB, otherwise stepped over (and the fields numbered instead).
    std::vector<std::string> readFieldNames(ElementStream& in, std::uint64_t& left,
                                            const Tag& namesTag, std::uint32_t nameLength,
                                            std::uint64_t fieldCount, const std::string& name) {
        std::vector<std::string> names;
        std::vector<unsigned char> text;
        if (namesTag.isSmall) {
            text.assign(namesTag.packed, namesTag.packed + namesTag.bytes);
        } else if (namesTag.bytes <= 64 * 1024) {
            text.resize(static_cast<std::size_t>(namesTag.bytes));
            readBytes(in, left, text.data(), text.size(), name, "field names");
            skipBytes(in, left, std::min(left, calcPadding(namesTag.bytes)), name, "field names");
        } else {
            skipData(in, left, namesTag, name, "field names");
        }
        for (std::uint64_t f = 0; (f + 1) * nameLength <= text.size() && f < fieldCount; ++f) {
            const auto begin = text.begin() + static_cast<std::ptrdiff_t>(f * nameLength);
            const auto end = begin + static_cast<std::ptrdiff_t>(nameLength);
            names.emplace_back(begin, std::find(begin, end, '\0'));
        }
        return names;
    }

    // One cell element or struct field: a miMATRIX tag, then its contents.
    void checkNestedArray(ElementStream& in, std::uint64_t& left, const std::string& name,
                          Role role, int depth) {
        unsigned char raw[8];
        readBytes(in, left, raw, 8, name, "array element tag");
        const std::uint32_t type = get32(raw);
        const std::uint64_t bytes = get32(raw + 4);
        if (type != miMATRIX)
            fail(name,
                 "expected an array element (miMATRIX), got " + getTypeName(type) + ": corrupt");
        if (bytes > left)
            fail(name, "the array element claims " + std::to_string(bytes) +
                           " bytes, but its parent has only " + std::to_string(left) +
                           " left: corrupt");
        if (++nestedArrays_ > kMaxNestedArrays)
            fail(name, "more than " + std::to_string(kMaxNestedArrays) +
                           " cell elements and struct fields in one file are not supported");
        if (bytes > 0) checkArray(in, bytes, role, name, depth + 1);
        left -= bytes;
    }

    std::string path_;
    bool swapped_;
    bool compressed_ = false;
    std::string location_;  // "data element at byte N" of the current variable
    std::uint64_t nestedArrays_ = 0;
};

}  // namespace

namespace {

// checkMatFileLayout() of a file of `size` bytes read through `bytes`.
MatFileFormat checkLayout(const std::string& path, FileBytes& bytes, std::uint64_t size) {
    // Only v5 and v7.3 files are read; anything else (a v4 file has no header,
    // and matio would trust its dimensions) is refused before matio sees it.
    const Error notMat({path, 0, "", -1}, "not a MAT file: no MATLAB v5 or v7.3 header");
    if (size < 128) throw notMat;
    unsigned char header[128];
    if (!bytes.read(0, header, 128)) throw notMat;
    const bool swapped = header[126] == 'M' && header[127] == 'I';  // written big-endian
    const bool native = header[126] == 'I' && header[127] == 'M';
    if (!swapped && !native) throw notMat;
    const unsigned version =
        swapped ? (header[124] << 8 | header[125]) : (header[125] << 8 | header[124]);
    if (version == 0x0200) return MatFileFormat::V73;
    if (version != 0x0100) throw notMat;

    LayoutChecker checker(path, swapped);
    FileWindow window(bytes);
    std::uint64_t offset = 128;
    while (offset + 8 <= size) {
        unsigned char tag[8];
        if (!window.read(offset, tag, 8, size)) break;
        const std::uint32_t type = read32(tag, swapped);
        const std::uint64_t bytesOf = read32(tag + 4, swapped);
        // matio lists variables up to the first element of another type.
        if (type != miMATRIX && type != miCOMPRESSED) break;
        if (offset + 8 + bytesOf > size)
            throw Error({path, 0, "data element at byte " + std::to_string(offset), -1},
                        "claims " + std::to_string(bytesOf) + " bytes but the file ends after " +
                            std::to_string(size - offset - 8) + ": truncated or corrupt");
        // matio stops where an element would end past 2 GiB.
        if (offset + 8 + bytesOf >
            static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
            break;
        checker.checkTopLevel(bytes, window, offset, type, bytesOf);
        offset += 8 + bytesOf;  // no padding between top-level elements (as matio)
    }
    return MatFileFormat::V5;
}

}  // namespace

MatFileFormat checkMatFileLayout(const std::string& path) {
    checkInputFile(path, InputKind::Trial);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error({path, 0, "", -1}, "cannot open the file (missing or unreadable)");
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::uint64_t>(in.tellg());
    FileBytes bytes(in);
    return checkLayout(path, bytes, size);
}

MatFileFormat checkMatFileLayout(const std::string& path, const unsigned char* data,
                                 std::uint64_t size) {
    FileBytes bytes(data, size);
    return checkLayout(path, bytes, size);
}

}  // namespace jointkin
