// The walk of mat_v5_elements.h: a top-level element's tag (no padding
// between top-level elements, as matio reads them), then inside the array its
// array flags, dimensions, name and real part, each padded to 8 bytes, or a
// "small" element packed in its tag.
#include "formats/mat_v5_elements.h"

#include <cstring>
#include <limits>

#include "formats/mat_v5_check.h"

namespace jointkin {
namespace {

constexpr std::uint64_t kHeaderBytes = 128;

std::uint32_t read32(const unsigned char* at) {
    std::uint32_t v;
    std::memcpy(&v, at, 4);
    return v;  // little-endian files only, on a little-endian machine
}

// The sub-element at `at` of an array element that ends at `end`, or nullopt.
std::optional<MatElement> readSub(const unsigned char* file, std::uint64_t at, std::uint64_t end) {
    if (at + 8 > end) return std::nullopt;
    const std::uint32_t word = read32(file + at);
    MatElement e;
    if (word >> 16 != 0) {
        e.type = word & 0xffff;
        e.bytes = word >> 16;
        e.dataAt = at + 4;
        e.nextAt = at + 8;
        return e.bytes <= 4 ? std::optional(e) : std::nullopt;
    }
    e.type = word;
    e.bytes = read32(file + at + 4);
    e.dataAt = at + 8;
    if (e.bytes > end - e.dataAt) return std::nullopt;
    e.nextAt = e.dataAt + e.bytes + (8 - e.bytes % 8) % 8;
    return e;
}

}  // namespace

std::optional<std::vector<MatV5Variable>> listMatV5Variables(const unsigned char* file,
                                                             std::uint64_t size) {
    if (size < kHeaderBytes || file[126] != 'I' || file[127] != 'M') return std::nullopt;
    constexpr auto kMatioEnd = static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max());
    std::vector<MatV5Variable> variables;
    for (std::uint64_t at = kHeaderBytes; at + 8 <= size;) {
        const std::uint32_t type = read32(file + at);
        const std::uint64_t end = at + 8 + read32(file + at + 4);
        if (type == miCOMPRESSED) return std::nullopt;
        if (type != miMATRIX || end > size || end > kMatioEnd) break;
        MatV5Variable var;
        const std::optional<MatElement> flags = readSub(file, at + 8, end);
        if (!flags || flags->bytes != 8 || (flags->type != miUINT32 && flags->type != miINT32))
            return std::nullopt;
        const std::uint32_t flagWord = read32(file + flags->dataAt);
        var.arrayClass = flagWord & 0xff;
        var.isComplex = (flagWord & kComplexFlag) != 0;
        var.isLogical = (flagWord & kLogicalFlag) != 0;
        // Before the layout check (MappedMatTrial) the sizes are unchecked:
        // no more than 13 dimensions and 64 name bytes are taken (the check
        // refuses more dimensions; longer names go to matio).
        const std::optional<MatElement> dims = readSub(file, flags->nextAt, end);
        if (!dims || dims->type != miINT32 || dims->bytes % 4 != 0 || dims->bytes < 8 ||
            dims->bytes > 4 * 13)
            return std::nullopt;
        for (std::uint64_t d = 0; d < dims->bytes; d += 4) {
            const auto dim = static_cast<std::int32_t>(read32(file + dims->dataAt + d));
            if (dim < 0) return std::nullopt;
            var.dims.push_back(static_cast<std::uint64_t>(dim));
        }
        const std::optional<MatElement> name = readSub(file, dims->nextAt, end);
        if (!name || name->type != miINT8 || name->bytes > 64) return std::nullopt;
        var.name.assign(reinterpret_cast<const char*>(file + name->dataAt), name->bytes);
        var.name.resize(std::strlen(var.name.c_str()));
        const bool hasValues =
            var.arrayClass == mxCHAR || (var.arrayClass >= mxDOUBLE && var.arrayClass <= mxUINT64);
        if (hasValues) {
            const std::optional<MatElement> real = readSub(file, name->nextAt, end);
            if (!real) return std::nullopt;
            var.real = *real;
        }
        variables.push_back(std::move(var));
        at = end;
    }
    return variables;
}

}  // namespace jointkin
