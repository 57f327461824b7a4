// C3D reader (c3d_format.h has the layout; c3d_writer.cpp writes).
#include "jointkin/c3d_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>

#include "formats/c3d_format.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"
#include "support/input_file.h"
#include "support/numbers.h"
#include "support/text.h"

namespace jointkin {
using namespace c3d;
namespace {

using text::formatNumber;

// C3D pads labels and descriptions with blanks or NULs.
std::string trimText(const std::string& text) {
    return text::trim(text, text::kWhitespaceOrNul);
}

std::string formatCount(std::uint64_t value) {
    return std::to_string(value);
}

/// Decodes a VAX F-float whose 16-bit words are already in IEEE order:
/// sign, 8-bit exponent (bias 128), 23-bit fraction with hidden 0.1 bit, so
/// the value is the IEEE reading divided by 4. Exponent 0 is zero (or the
/// reserved operand when the sign is set, returned as NaN).
double decodeVaxFloat(std::uint32_t bits) {
    const bool negative = (bits >> 31) != 0;
    const int exponent = static_cast<int>((bits >> 23) & 0xffu);
    const std::uint32_t fraction = bits & 0x7fffffu;
    if (exponent == 0) return negative ? kNaN : 0.0;
    const double value =
        std::ldexp(1.0 + static_cast<double>(fraction) / 8388608.0, exponent - 129);
    return negative ? -value : value;
}

/// Bounds-checked view of the whole file in the byte order of its processor.
class ByteReader {
  public:
    ByteReader(const std::vector<std::uint8_t>& bytes, const std::string& path)
        : bytes_(bytes), path_(path) {}

    void setProcessor(C3dProcessor processor) { processor_ = processor; }
    std::size_t size() const { return bytes_.size(); }

    /// Throws unless bytes [pos, pos + count) exist; `item` names what is read.
    void require(std::size_t pos, std::size_t count, const std::string& item) const {
        if (pos > bytes_.size() || count > bytes_.size() - pos)
            throwC3dError(path_, item,
                          "needs bytes " + formatCount(pos) + " to " + formatCount(pos + count) +
                              " but the file has only " + formatCount(bytes_.size()) +
                              " bytes (truncated file?)");
    }

    unsigned getU8(std::size_t pos, const std::string& item) const {
        require(pos, 1, item);
        return bytes_[pos];
    }
    int getI8(std::size_t pos, const std::string& item) const {
        return static_cast<int>(static_cast<std::int8_t>(getU8(pos, item)));
    }
    unsigned getU16(std::size_t pos, const std::string& item) const {
        require(pos, 2, item);
        const unsigned b0 = bytes_[pos], b1 = bytes_[pos + 1];
        return processor_ == C3dProcessor::Mips ? (b0 << 8) | b1 : b0 | (b1 << 8);
    }
    int getI16(std::size_t pos, const std::string& item) const {
        const unsigned u = getU16(pos, item);
        return u >= 0x8000u ? static_cast<int>(u) - 0x10000 : static_cast<int>(u);
    }
    double getFloat(std::size_t pos, const std::string& item) const {
        require(pos, 4, item);
        const std::uint32_t b0 = bytes_[pos], b1 = bytes_[pos + 1], b2 = bytes_[pos + 2],
                            b3 = bytes_[pos + 3];
        switch (processor_) {
            case C3dProcessor::Intel:
                return makeIeee(b0 | (b1 << 8) | (b2 << 16) | (b3 << 24));
            case C3dProcessor::Mips:
                return makeIeee((b0 << 24) | (b1 << 16) | (b2 << 8) | b3);
            case C3dProcessor::Dec:
                // The word holding sign and exponent comes first on DEC.
                return decodeVaxFloat(b2 | (b3 << 8) | (b0 << 16) | (b1 << 24));
        }
        return kNaN;
    }
    std::string getText(std::size_t pos, std::size_t count, const std::string& item) const {
        require(pos, count, item);
        return std::string(reinterpret_cast<const char*>(bytes_.data() + pos), count);
    }

  private:
    static double makeIeee(std::uint32_t bits) {
        float value;
        std::memcpy(&value, &bits, sizeof value);
        return static_cast<double>(value);
    }

    const std::vector<std::uint8_t>& bytes_;
    const std::string& path_;
    C3dProcessor processor_ = C3dProcessor::Intel;
};

struct C3dHeader {
    unsigned pointCount = 0;
    unsigned analogValuesPerFrame = 0;
    unsigned firstFrame = 0, lastFrame = 0;
    double scale = 0;
    unsigned dataStart = 0;  // 1-based block
    unsigned analogSamplesPerFrame = 0;
    double rate_hz = 0;
    std::vector<C3dEvent> events;
};

C3dHeader readHeader(const ByteReader& in, const std::string& path) {
    static const std::string item = "header";
    C3dHeader h;
    in.require(0, kBlockBytes, item);
    h.pointCount = in.getU16(2, item);
    h.analogValuesPerFrame = in.getU16(4, item);
    h.firstFrame = in.getU16(6, item);
    h.lastFrame = in.getU16(8, item);
    h.scale = in.getFloat(12, item);
    h.dataStart = in.getU16(16, item);
    h.analogSamplesPerFrame = in.getU16(18, item);
    h.rate_hz = in.getFloat(20, item);
    if (in.getU16(kHeaderEventKeyByte, item) != kHeaderEventKey) return h;
    const int count = in.getI16(kHeaderEventCountByte, item);
    if (count < 0 || count > kMaxHeaderEvents)
        throwC3dError(path, "header events",
                      "event count (word 151) is " + std::to_string(count) + ", expected 0 to " +
                          std::to_string(kMaxHeaderEvents));
    for (int i = 0; i < count; ++i) {
        const auto k = static_cast<std::size_t>(i);
        C3dEvent e;
        e.time_s = in.getFloat(kHeaderEventTimesByte + 4 * k, item);
        e.label = trimText(in.getText(kHeaderEventLabelsByte + 4 * k, 4, item));
        e.fromHeader = true;  // the display flags (word 189 on) are not kept
        h.events.push_back(e);
    }
    return h;
}

/// Reads the groups and parameters in [begin, end). Entries are linked by
/// the "offset to next" word (unsigned, counted from that word; 0 = last);
/// a zero name length also ends the list.
std::vector<C3dParameter> readParameters(const ByteReader& in, const std::string& path,
                                         std::size_t begin, std::size_t end) {
    static const std::string section = "parameter section";
    const auto requireInSection = [&](std::size_t pos, std::size_t count, const std::string& item,
                                      const std::string& what) {
        if (pos > end || count > end - pos)
            throwC3dError(path, item,
                          what + " (bytes " + formatCount(pos) + " to " + formatCount(pos + count) +
                              ") runs past the end of the parameter section at byte " +
                              formatCount(end));
    };
    std::map<int, std::string> groupNames;
    std::vector<std::pair<int, C3dParameter>> found;
    std::size_t pos = begin;
    while (pos + 2 <= end) {
        const int nameLength = in.getI8(pos, section);
        const int id = in.getI8(pos + 1, section);
        if (nameLength == 0) break;
        const auto nameBytes = static_cast<std::size_t>(std::abs(nameLength));
        const std::size_t namePos = pos + 2;
        const std::string entryItem = "parameter section entry at byte " + formatCount(pos);
        requireInSection(namePos, nameBytes + 2, entryItem, "name and offset");
        const std::string name = in.getText(namePos, nameBytes, entryItem);
        const std::size_t offsetPos = namePos + nameBytes;
        const unsigned offset = in.getU16(offsetPos, entryItem);
        std::size_t cursor = offsetPos + 2;
        std::string item = name;
        if (id < 0) {
            item = "group " + name;
            requireInSection(cursor, 1, item, "description length");
            const std::size_t descLength = in.getU8(cursor, item);
            requireInSection(cursor + 1, descLength, item, "description");
            if (groupNames.count(-id) == 0) groupNames[-id] = trimText(name);
            cursor += 1 + descLength;
        } else if (id > 0) {
            C3dParameter p;
            p.name = trimText(name);
            p.locked = nameLength < 0;
            const auto group = groupNames.find(id);  // groups usually come first
            item = group != groupNames.end()
                       ? group->second + ":" + p.name
                       : "parameter " + p.name + " (group " + std::to_string(id) + ")";
            requireInSection(cursor, 2, item, "type and dimension count");
            p.type = in.getI8(cursor, item);
            if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
                throwC3dError(path, item,
                              "data type is " + std::to_string(p.type) +
                                  ", expected -1 (char), 1 (byte), 2 (int16) or 4 (float)");
            const std::size_t dimCount = in.getU8(cursor + 1, item);
            cursor += 2;
            requireInSection(cursor, dimCount, item, "dimensions");
            std::uint64_t elements = 1;
            for (std::size_t d = 0; d < dimCount; ++d) {
                const unsigned dim = in.getU8(cursor + d, item);
                p.dims.push_back(static_cast<int>(dim));
                // Capped just past the section so that it cannot overflow.
                elements = std::min<std::uint64_t>(elements * dim, end + 1);
            }
            cursor += dimCount;
            const auto width = static_cast<std::uint64_t>(std::abs(p.type));
            const std::uint64_t dataBytes = elements * width;
            if (dataBytes > end - std::min(cursor, end))
                throwC3dError(
                    path, item,
                    "data of " + std::to_string(elements) + " x " + std::to_string(width) +
                        " bytes from byte " + formatCount(cursor) +
                        " runs past the end of the parameter section at byte " + formatCount(end));
            const auto count = static_cast<std::size_t>(elements);
            p.dataOffset = cursor;
            if (p.type == -1) {
                const std::size_t length = p.dims.empty() ? 1 : static_cast<std::size_t>(p.dims[0]);
                const std::size_t strings = length == 0 ? 0 : count / length;
                for (std::size_t s = 0; s < strings; ++s)
                    p.strings.push_back(trimText(in.getText(cursor + s * length, length, item)));
                if (length == 0 && !p.dims.empty()) {
                    std::uint64_t columns = 1;  // [0, n, ...]: n empty strings
                    for (std::size_t d = 1; d < p.dims.size(); ++d)
                        columns = std::min<std::uint64_t>(
                            columns * static_cast<std::uint64_t>(p.dims[d]), end);
                    p.strings.assign(static_cast<std::size_t>(columns), "");
                }
            } else {
                p.numbers.reserve(count);
                for (std::size_t k = 0; k < count; ++k) {
                    const std::size_t at = cursor + k * static_cast<std::size_t>(width);
                    if (p.type == 1)
                        p.numbers.push_back(in.getU8(at, item));
                    else if (p.type == 2)
                        p.numbers.push_back(in.getI16(at, item));
                    else
                        p.numbers.push_back(in.getFloat(at, item));
                }
            }
            cursor += static_cast<std::size_t>(dataBytes);
            requireInSection(cursor, 1, item, "description length");
            const std::size_t descLength = in.getU8(cursor, item);
            requireInSection(cursor + 1, descLength, item, "description");
            p.description = trimText(in.getText(cursor + 1, descLength, item));
            cursor += 1 + descLength;
            found.emplace_back(id, std::move(p));
        }
        if (offset == 0) break;
        std::size_t next = offsetPos + offset;
        // Some SGI files (C3D.org sample02) hold one offset in the other byte
        // order; accept it swapped when only that lands after this entry.
        const std::size_t swapped = offsetPos + (((offset & 0xffu) << 8) | (offset >> 8));
        if ((next > end || next < cursor) && swapped <= end && swapped >= cursor) next = swapped;
        if (next > end)
            throwC3dError(path, item,
                          "offset to the next entry points to byte " + formatCount(next) +
                              ", past the end of the parameter section at byte " +
                              formatCount(end));
        if (next < cursor)
            throwC3dError(path, item,
                          "offset to the next entry points to byte " + formatCount(next) +
                              ", inside this entry (which ends at byte " + formatCount(cursor) +
                              ")");
        pos = next;
    }
    std::vector<C3dParameter> parameters;
    parameters.reserve(found.size());
    for (auto& [id, p] : found) {
        const auto g = groupNames.find(id);
        if (g != groupNames.end()) p.group = g->second;
        parameters.push_back(std::move(p));
    }
    return parameters;
}

const C3dParameter* findIn(const std::vector<C3dParameter>& parameters, const std::string& group,
                           const std::string& name) {
    const std::string g = text::toUpper(group), n = text::toUpper(name);
    for (const C3dParameter& p : parameters)
        if (text::toUpper(p.group) == g && text::toUpper(p.name) == n) return &p;
    return nullptr;
}

/// Typed access to the parameters of one file, with errors naming it.
class ParameterTable {
  public:
    ParameterTable(const std::vector<C3dParameter>& parameters, const std::string& path)
        : parameters_(parameters), path_(path) {}

    const C3dParameter* find(const std::string& group, const std::string& name) const {
        return findIn(parameters_, group, name);
    }

    /// First value of a numeric parameter. A negative int16 is read as
    /// unsigned when `isCount` (the format allows counts up to 65535).
    std::optional<double> findNumber(const std::string& group, const std::string& name,
                                     bool isCount) const {
        const C3dParameter* p = find(group, name);
        if (!p) return std::nullopt;
        if (p->type == -1 || p->numbers.empty())
            throwC3dError(path_, group + ":" + name,
                          p->type == -1 ? "expected a number, found characters"
                                        : "expected a value, found an empty array");
        double value = p->numbers.front();
        if (isCount && p->type == 2 && value < 0) value += 65536;
        return value;
    }

    std::optional<std::size_t> findCount(const std::string& group, const std::string& name) const {
        const std::optional<double> value = findNumber(group, name, true);
        if (!value) return std::nullopt;
        if (!(*value >= 0) || *value > 1e9 || std::floor(*value) != *value)
            throwC3dError(path_, group + ":" + name,
                          "expected a whole number >= 0, found " + formatNumber(*value));
        return static_cast<std::size_t>(*value);
    }

    /// Strings of GROUP:NAME, then NAME2, NAME3 ... (how LABELS grows past
    /// 255 entries). nullopt when NAME itself is absent.
    std::optional<std::vector<std::string>> findStrings(const std::string& group,
                                                        const std::string& name) const {
        std::vector<std::string> all;
        for (int k = 1;; ++k) {
            const std::string n = k == 1 ? name : name + std::to_string(k);
            const C3dParameter* p = find(group, n);
            if (!p) {
                if (k == 1) return std::nullopt;
                break;
            }
            if (p->type != -1)
                throwC3dError(path_, group + ":" + n, "expected characters, found numbers");
            all.insert(all.end(), p->strings.begin(), p->strings.end());
        }
        return all;
    }

  private:
    const std::vector<C3dParameter>& parameters_;
    const std::string& path_;
};

std::vector<std::uint8_t> readWholeFile(const std::string& path) {
    checkInputFile(path, InputKind::Trial);
    std::ifstream file(path, std::ios::binary);
    if (!file) throwC3dError(path, "", "cannot open the file for reading");
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)),
                                    std::istreambuf_iterator<char>());
    if (file.bad()) throwC3dError(path, "", "read error");
    return bytes;
}

/// Frame layout derived from header and parameters, all cross-checked.
struct C3dLayout {
    std::size_t points = 0;
    std::size_t frames = 0;
    std::size_t analogChannels = 0;
    std::size_t analogSamplesPerFrame = 0;
    std::size_t dataBegin = 0;  // byte offset
    bool unsignedAnalog = false;
};

void readEventGroup(const ParameterTable& table, const std::string& path, C3dFile& file) {
    const C3dParameter* times = table.find("EVENT", "TIMES");
    std::optional<std::size_t> used = table.findCount("EVENT", "USED");
    if (!times && !used) return;
    if (!times) {
        if (*used > 0)
            throwC3dError(path, "EVENT:TIMES",
                          "missing, but EVENT:USED is " + std::to_string(*used));
        return;
    }
    if (times->type == -1) throwC3dError(path, "EVENT:TIMES", "expected numbers, found characters");
    const std::size_t count = used ? *used : times->numbers.size() / 2;
    if (times->numbers.size() < 2 * count)
        throwC3dError(path, "EVENT:TIMES",
                      "holds " + std::to_string(times->numbers.size()) +
                          " values, expected 2 (minutes, seconds) for each of the " +
                          std::to_string(count) + " events of EVENT:USED");
    const std::vector<std::string> labels =
        table.findStrings("EVENT", "LABELS").value_or(std::vector<std::string>{});
    const std::vector<std::string> contexts =
        table.findStrings("EVENT", "CONTEXTS").value_or(std::vector<std::string>{});
    if (count == 0) return;
    file.events.clear();
    for (std::size_t i = 0; i < count; ++i) {
        C3dEvent e;
        e.time_s = times->numbers[2 * i] * 60 + times->numbers[2 * i + 1];
        if (i < labels.size()) e.label = labels[i];
        if (i < contexts.size()) e.context = contexts[i];
        file.events.push_back(e);
    }
}

/// Points: count, labels, units, storage, rate, frames and where the data
/// start (after the parameter section, block `parameterEndBlock`); throws on
/// any disagreement between header and parameters that would move the data.
void findPointLayout(const C3dHeader& header, const ParameterTable& table,
                     std::size_t parameterEndBlock, const std::string& path, C3dFile& file,
                     C3dLayout& layout) {
    layout.points = header.pointCount;
    if (std::optional<std::size_t> used = table.findCount("POINT", "USED")) {
        if (*used != header.pointCount)
            throwC3dError(path, "POINT:USED",
                          "is " + std::to_string(*used) + " but header word 2 says " +
                              std::to_string(header.pointCount) + " points");
        layout.points = *used;
    }

    // Labels: every used point must have one.
    const std::vector<std::string> labels =
        table.findStrings("POINT", "LABELS").value_or(std::vector<std::string>{});
    if (labels.size() < layout.points)
        throwC3dError(path, "POINT:LABELS",
                      "holds " + std::to_string(labels.size()) + " labels, expected at least " +
                          std::to_string(layout.points) + " (POINT:USED)");
    std::vector<std::string> descriptions =
        table.findStrings("POINT", "DESCRIPTIONS").value_or(std::vector<std::string>{});
    descriptions.resize(layout.points);
    file.descriptions = descriptions;
    for (std::size_t m = 0; m < layout.points; ++m) {
        const std::string& full = labels[m];
        const std::size_t colon = full.find(':');
        std::string subject;
        std::string label = full;
        if (colon != std::string::npos) {
            subject = trimText(full.substr(0, colon));
            label = trimText(full.substr(colon + 1));
        }
        if (file.subject.empty()) file.subject = subject;
        file.labels.push_back(label);
        file.labelSubjects.push_back(subject);
    }
    if (const C3dParameter* units = table.find("POINT", "UNITS")) {
        if (units->type != -1)
            throwC3dError(path, "POINT:UNITS", "expected characters, found numbers");
        if (!units->strings.empty()) file.units = units->strings.front();
    }

    // Storage format and resolution.
    file.scale = table.findNumber("POINT", "SCALE", false).value_or(header.scale);
    if (!std::isfinite(file.scale) || file.scale == 0)
        throwC3dError(path, "POINT:SCALE",
                      "is " + formatNumber(file.scale) + ", expected a non-zero number");
    if ((file.scale < 0) != (header.scale < 0))
        throwC3dError(path, "POINT:SCALE",
                      "is " + formatNumber(file.scale) + " but the header scale (words 7-8) is " +
                          formatNumber(header.scale) +
                          ": they disagree on float (negative) or integer storage");
    file.isFloat = file.scale < 0;

    file.rate_hz = table.findNumber("POINT", "RATE", false).value_or(header.rate_hz);
    if (!std::isfinite(file.rate_hz) || file.rate_hz <= 0)
        throwC3dError(
            path, "POINT:RATE",
            "is " + formatNumber(file.rate_hz) + ", expected a positive frame rate in Hz");

    // Frames: header words 4-5, POINT:FRAMES when the header has saturated.
    if (header.firstFrame == 0)
        throwC3dError(path, "header", "first frame (word 4) is 0, expected 1 or more");
    if (header.lastFrame + 1 < header.firstFrame)
        throwC3dError(path, "header",
                      "last frame (word 5) " + std::to_string(header.lastFrame) +
                          " is before the first frame (word 4) " +
                          std::to_string(header.firstFrame));
    layout.frames = header.lastFrame + 1 - header.firstFrame;
    if (std::optional<std::size_t> frames = table.findCount("POINT", "FRAMES")) {
        if (*frames != layout.frames) {
            if (header.lastFrame != 0xffffu)
                throwC3dError(path, "POINT:FRAMES",
                              "is " + std::to_string(*frames) + " but the header (words 4-5) has " +
                                  std::to_string(layout.frames) + " frames");
            layout.frames = *frames;  // header could not hold the last frame
        }
    }
    file.firstFrame = static_cast<int>(header.firstFrame);
    file.lastFrame = static_cast<int>(header.firstFrame + layout.frames) - 1;

    // Data start block, after the parameter section.
    std::size_t dataStart = header.dataStart;
    if (std::optional<std::size_t> start = table.findCount("POINT", "DATA_START")) {
        if (*start != header.dataStart)
            throwC3dError(path, "POINT:DATA_START",
                          "is block " + std::to_string(*start) + " but header word 9 says block " +
                              std::to_string(header.dataStart));
        dataStart = *start;
    }
    if (dataStart < parameterEndBlock)
        throwC3dError(path, "POINT:DATA_START",
                      "is block " + std::to_string(dataStart) +
                          ", inside the header or parameter section (data may start at block " +
                          std::to_string(parameterEndBlock) + ")");
    layout.dataBegin = (dataStart - 1) * kBlockBytes;
}

/// Analog channels and samples per point frame, from ANALOG:USED and
/// ANALOG:RATE or, without them, the header words 3 and 10.
void findAnalogLayout(const C3dHeader& header, const ParameterTable& table, const std::string& path,
                      C3dFile& file, C3dLayout& layout) {
    if (std::optional<std::size_t> used = table.findCount("ANALOG", "USED")) {
        layout.analogChannels = *used;
        const std::optional<double> analogRate = table.findNumber("ANALOG", "RATE", false);
        file.analogRate_hz = analogRate ? *analogRate : file.rate_hz * header.analogSamplesPerFrame;
        if (layout.analogChannels > 0) {
            const double ratio = file.analogRate_hz / file.rate_hz;
            const double whole = std::round(ratio);
            if (!std::isfinite(ratio) || whole < 1 || whole > 65535 ||
                std::abs(ratio - whole) > 1e-4 * whole)  // rates are floats
                throwC3dError(path, "ANALOG:RATE",
                              "is " + formatNumber(file.analogRate_hz) +
                                  " Hz, expected a whole multiple of POINT:RATE " +
                                  formatNumber(file.rate_hz) + " Hz");
            layout.analogSamplesPerFrame = static_cast<std::size_t>(whole);
            const std::size_t values = layout.analogChannels * layout.analogSamplesPerFrame;
            if (values <= 0xffffu && values != header.analogValuesPerFrame)
                throwC3dError(path, "ANALOG:USED",
                              "ANALOG:USED " + std::to_string(layout.analogChannels) + " x " +
                                  std::to_string(layout.analogSamplesPerFrame) +
                                  " samples per frame = " + std::to_string(values) +
                                  " analog values per frame, but header word 3 says " +
                                  std::to_string(header.analogValuesPerFrame));
        }
    } else if (header.analogValuesPerFrame > 0) {
        const std::size_t perFrame = header.analogSamplesPerFrame;
        if (perFrame == 0 || header.analogValuesPerFrame % perFrame != 0)
            throwC3dError(path, "header",
                          "analog values per frame (word 3) " +
                              std::to_string(header.analogValuesPerFrame) +
                              " is not a multiple of the samples per frame (word 10) " +
                              std::to_string(perFrame));
        layout.analogSamplesPerFrame = perFrame;
        layout.analogChannels = header.analogValuesPerFrame / perFrame;
        file.analogRate_hz = file.rate_hz * static_cast<double>(perFrame);
    }
    if (layout.analogChannels == 0) {
        layout.analogSamplesPerFrame = 0;
        file.analogRate_hz = 0;
    }
    if (const C3dParameter* format = table.find("ANALOG", "FORMAT"))
        layout.unsignedAnalog = format->type == -1 && !format->strings.empty() &&
                                text::toUpper(format->strings.front()) == "UNSIGNED";
}

/// The file must hold every frame the layout promises.
void checkDataSize(const C3dLayout& layout, const ByteReader& in, const std::string& path,
                   const C3dFile& file) {
    const std::size_t dataStart = layout.dataBegin / kBlockBytes + 1;
    const double valueBytes = file.isFloat ? 4 : 2;
    const double frameBytes =
        valueBytes * (4.0 * static_cast<double>(layout.points) +
                      static_cast<double>(layout.analogChannels * layout.analogSamplesPerFrame));
    const double needed =
        static_cast<double>(layout.dataBegin) + static_cast<double>(layout.frames) * frameBytes;
    if (needed > static_cast<double>(in.size()))
        throwC3dError(path, "data section",
                      std::to_string(layout.frames) + " frames of " + formatNumber(frameBytes) +
                          " bytes from block " + std::to_string(dataStart) + " need " +
                          formatNumber(needed) + " bytes, the file has " + formatCount(in.size()) +
                          " (truncated file?)");
    if (frameBytes == 0 && layout.frames > 10000000)
        throwC3dError(path, "POINT:FRAMES",
                      std::to_string(layout.frames) + " frames without any point or analog data");
}

/// Works out where the frames are and how big they are.
C3dLayout findLayout(const C3dHeader& header, const ParameterTable& table,
                     std::size_t parameterEndBlock, const ByteReader& in, const std::string& path,
                     C3dFile& file) {
    C3dLayout layout;
    findPointLayout(header, table, parameterEndBlock, path, file, layout);
    findAnalogLayout(header, table, path, file, layout);
    checkDataSize(layout, in, path, file);
    file.analogLabels = table.findStrings("ANALOG", "LABELS").value_or(std::vector<std::string>{});
    file.analogLabels.resize(layout.analogChannels);
    file.analogUnits = table.findStrings("ANALOG", "UNITS").value_or(std::vector<std::string>{});
    file.analogUnits.resize(layout.analogChannels);
    return layout;
}

// The label without a "Subject:" prefix, as POINT:LABELS is read.
std::string removeSubjectPrefix(const std::string& label) {
    const std::size_t colon = label.find(':');
    return colon == std::string::npos ? label : trimText(label.substr(colon + 1));
}

/// pointTypes and pointUnits: a point whose label a type parameter (POINT:ANGLES
/// ...) lists is of that type; each type's unit is POINT:<unit name>_UNITS,
/// the unit name from POINT:TYPE_GROUPS or the type without its plural "S".
void findPointTypes(const ParameterTable& table, C3dFile& file) {
    std::vector<std::pair<std::string, std::string>> types = {
        // (type, unit name)
        {"ANGLES", "ANGLE"}, {"FORCES", "FORCE"},   {"MOMENTS", "MOMENT"},
        {"POWERS", "POWER"}, {"SCALARS", "SCALAR"}, {"REACTIONS", "REACTION"}};
    if (const C3dParameter* groups = table.find("POINT", "TYPE_GROUPS"))
        for (std::size_t k = 0; groups->type == -1 && k + 1 < groups->strings.size(); k += 2) {
            const std::string type = text::toUpper(groups->strings[k]);
            const std::string unit = text::toUpper(groups->strings[k + 1]);
            const auto known = std::find_if(types.begin(), types.end(),
                                            [&](const auto& t) { return t.first == type; });
            if (known != types.end())
                known->second = unit;
            else if (!type.empty())
                types.emplace_back(type, unit);
        }
    file.pointTypes.assign(file.labels.size(), "");
    file.pointUnits.assign(file.labels.size(), file.units);
    for (const auto& [type, unitName] : types) {
        const C3dParameter* listed = table.find("POINT", type);
        if (!listed || listed->type != -1) continue;
        std::string unit;
        if (const C3dParameter* u = table.find("POINT", unitName + "_UNITS"))
            if (u->type == -1 && !u->strings.empty()) unit = u->strings.front();
        for (const std::string& entry : listed->strings) {
            const std::string label = removeSubjectPrefix(entry);
            for (std::size_t m = 0; m < file.labels.size(); ++m)
                if (!label.empty() && file.labels[m] == label && file.pointTypes[m].empty()) {
                    file.pointTypes[m] = type;
                    file.pointUnits[m] = unit;
                }
        }
    }
}

void readFrames(const ByteReader& in, const C3dLayout& layout, C3dFile& file) {
    static const std::string item = "data section";
    const std::size_t valueBytes = file.isFloat ? 4 : 2;
    const std::size_t analogValues = layout.analogChannels * layout.analogSamplesPerFrame;
    const std::size_t frameBytes = valueBytes * (4 * layout.points + analogValues);
    const auto frames = static_cast<Eigen::Index>(layout.frames);
    const double resolution = std::abs(file.scale);
    file.points.assign(layout.points, Eigen::Matrix3Xd(3, frames));
    file.residuals.assign(layout.points, Eigen::RowVectorXd(frames));
    file.analog.resize(static_cast<Eigen::Index>(layout.analogChannels),
                       frames * static_cast<Eigen::Index>(layout.analogSamplesPerFrame));
    const auto getValue = [&](std::size_t pos) {
        return file.isFloat ? in.getFloat(pos, item) : static_cast<double>(in.getI16(pos, item));
    };
    for (Eigen::Index f = 0; f < frames; ++f) {
        std::size_t pos = layout.dataBegin + static_cast<std::size_t>(f) * frameBytes;
        for (std::size_t m = 0; m < layout.points; ++m, pos += 4 * valueBytes) {
            Eigen::Vector3d p(getValue(pos), getValue(pos + valueBytes),
                              getValue(pos + 2 * valueBytes));
            if (!file.isFloat) p *= resolution;
            // Residual word: camera mask in the high byte, residual / |scale|
            // in the low byte; negative means the sample is invalid.
            const double word = getValue(pos + 3 * valueBytes);
            const bool missing = !(word >= 0) || !p.allFinite() || (p.array() == 0).all();
            if (missing) {
                file.points[m].col(f).setConstant(kNaN);
                file.residuals[m](f) = -1;
            } else {
                file.points[m].col(f) = p;
                const auto bits = static_cast<unsigned>(std::min(word, 65535.0));
                file.residuals[m](f) = static_cast<double>(bits & 0xffu) * resolution;
            }
        }
        for (std::size_t s = 0; s < layout.analogSamplesPerFrame; ++s) {
            for (std::size_t c = 0; c < layout.analogChannels; ++c, pos += valueBytes) {
                double value = getValue(pos);
                if (!file.isFloat && layout.unsignedAnalog && value < 0) value += 65536;
                file.analog(static_cast<Eigen::Index>(c),
                            f * static_cast<Eigen::Index>(layout.analogSamplesPerFrame) +
                                static_cast<Eigen::Index>(s)) = value;
            }
        }
    }
}

}  // namespace

const char* toString(C3dProcessor processor) {
    switch (processor) {
        case C3dProcessor::Intel:
            return "Intel";
        case C3dProcessor::Dec:
            return "DEC";
        case C3dProcessor::Mips:
            return "MIPS";
    }
    return "Intel";
}

int C3dFile::analogSamplesPerFrame() const {
    if (analog.rows() == 0 || !(rate_hz > 0) || !(analogRate_hz > 0)) return 0;
    const double ratio = std::round(analogRate_hz / rate_hz);
    return ratio >= 1 && ratio <= 65535 ? static_cast<int>(ratio) : 0;
}

const C3dParameter* C3dFile::findParameter(const std::string& group,
                                           const std::string& name) const {
    return findIn(parameters, group, name);
}

C3dFile readC3dFile(const std::string& path) {
    const std::vector<std::uint8_t> bytes = readWholeFile(path);
    ByteReader in(bytes, path);
    C3dFile file;
    file.sourceFile = path;

    // Header word 1: parameter block and the C3D key.
    in.require(0, kBlockBytes, "header");
    const std::size_t parameterBlock = in.getU8(0, "header");
    const unsigned key = in.getU8(1, "header");
    if (key != kC3dKey)
        throwC3dError(path, "header",
                      "byte 2 is " + std::to_string(key) + ", expected 80 (0x50): not a C3D file");
    if (parameterBlock < 2)
        throwC3dError(path, "header",
                      "parameter section starts at block " + std::to_string(parameterBlock) +
                          " (byte 1), expected 2 or more");

    // Parameter section header: block count and processor type.
    const std::size_t parameterBegin = (parameterBlock - 1) * kBlockBytes;
    const std::string section = "parameter section";
    in.require(parameterBegin, 4, section);
    const std::size_t blockCount = in.getU8(parameterBegin + 2, section);
    const unsigned processorByte = in.getU8(parameterBegin + 3, section);
    switch (processorByte) {
        case kProcessorBase + 1:
            file.processor = C3dProcessor::Intel;
            break;
        case kProcessorBase + 2:
            file.processor = C3dProcessor::Dec;
            break;
        case kProcessorBase + 3:
            file.processor = C3dProcessor::Mips;
            break;
        default:
            throwC3dError(path, section,
                          "processor byte is " + std::to_string(processorByte) +
                              ", expected 84 (Intel), 85 (DEC) or 86 (MIPS)");
    }
    if (blockCount == 0)
        throwC3dError(path, section, "block count (byte 3) is 0, expected 1 or more");
    const std::size_t parameterEnd = parameterBegin + blockCount * kBlockBytes;
    in.require(parameterBegin, blockCount * kBlockBytes,
               section + " of " + std::to_string(blockCount) + " blocks");
    in.setProcessor(file.processor);

    const C3dHeader header = readHeader(in, path);
    file.parameters = readParameters(in, path, parameterBegin + 4, parameterEnd);
    const ParameterTable table(file.parameters, path);
    const C3dLayout layout = findLayout(header, table, parameterBlock + blockCount, in, path, file);
    file.events = header.events;
    readEventGroup(table, path, file);
    findPointTypes(table, file);
    readFrames(in, layout, file);
    return file;
}

std::vector<C3dChannelGroup> listC3dNonMarkerChannels(const C3dFile& file) {
    std::vector<C3dChannelGroup> groups;
    for (std::size_t m = 0; m < file.pointTypes.size(); ++m) {
        if (file.pointTypes[m].empty()) continue;
        auto group = std::find_if(groups.begin(), groups.end(), [&](const C3dChannelGroup& g) {
            return g.name == file.pointTypes[m];
        });
        if (group == groups.end()) {
            group = groups.insert(groups.end(), C3dChannelGroup{});
            group->name = file.pointTypes[m];
            group->rate_hz = file.rate_hz;
        }
        group->labels.push_back(file.labels[m]);
        group->units.push_back(file.pointUnits[m]);
        group->missingSamples.push_back(static_cast<long>((file.residuals[m].array() < 0).count()));
    }
    if (!file.analogLabels.empty()) {
        C3dChannelGroup& analog = groups.emplace_back();
        analog.name = "ANALOG";
        analog.rate_hz = file.analogRate_hz;
        analog.labels = file.analogLabels;
        analog.units = file.analogUnits;
        analog.missingSamples.assign(analog.labels.size(), 0);
    }
    return groups;
}

MarkerTrial readC3dTrial(const std::string& path, const TrialReadOptions& options) {
    const C3dFile file = readC3dFile(path);
    MarkerTrial trial;
    trial.sourceFile = path;

    // Unit: the file's POINT:UNITS, else the caller's.
    resolveTrialUnit(file.units.empty() ? std::nullopt : std::optional<std::string>(file.units),
                     options, {path, 0, "POINT:UNITS", -1}, trial);
    const double toMetres = metresPer(trial.fileUnit);

    // Labels: keep subject prefixes only to tell several subjects apart.
    bool severalSubjects = false;
    for (const std::string& s : file.labelSubjects)
        if (!s.empty() && s != file.subject) severalSubjects = true;
    std::map<std::string, int> seen;
    for (int m = 0; m < file.pointCount(); ++m) {
        const auto k = static_cast<std::size_t>(m);
        if (!file.pointTypes[k].empty()) {  // an angle, force ...: never read as a marker
            trial.nonMarkerPoints.push_back({file.labels[k], "POINT:" + file.pointTypes[k]});
            continue;
        }
        std::string label = file.labels[k];
        if (severalSubjects && !file.labelSubjects[k].empty())
            label = file.labelSubjects[k] + ":" + label;
        if (label.empty()) label = "point" + std::to_string(m + 1);
        const auto [it, inserted] = seen.emplace(label, m);
        if (!inserted)
            throwC3dError(path, "POINT:LABELS",
                          "points " + std::to_string(it->second + 1) + " and " +
                              std::to_string(m + 1) + " are both labelled '" + label + "'");
        trial.labels.push_back(label);
        trial.positions.push_back(file.points[k] * toMetres);
    }
    for (const C3dParameter& p : file.parameters)
        if (!p.group.empty() && !p.numbers.empty())
            trial.parameters.emplace(p.group + ":" + p.name, p.numbers);

    std::vector<double> time_s(static_cast<std::size_t>(file.frameCount()));
    for (std::size_t f = 0; f < time_s.size(); ++f)
        time_s[f] =
            (static_cast<double>(file.firstFrame - 1) + static_cast<double>(f)) / file.rate_hz;
    trial.time_s = std::move(time_s);
    // The times come from the rate, so they agree with it by construction.
    resolveTrialRate(DeclaredRate{file.rate_hz, "POINT:RATE", {path, 0, "POINT:RATE", -1}}, 0,
                     trial);
    return trial;
}

}  // namespace jointkin
