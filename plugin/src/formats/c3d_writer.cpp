// C3D writer: an Intel C3D with float storage, for tests and fuzz seeds
// (c3d_format.h has the layout; c3d_reader.cpp reads it back).
#include "jointkin/c3d_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "formats/c3d_format.h"
#include "support/text.h"

namespace jointkin {
using namespace c3d;
namespace {

using text::formatNumber;

/// Little-endian (Intel) byte sink.
class ByteWriter {
  public:
    std::vector<std::uint8_t> bytes;

    void putU8(unsigned value) { bytes.push_back(static_cast<std::uint8_t>(value & 0xffu)); }
    void putI8(int value) { putU8(static_cast<unsigned>(value) & 0xffu); }
    void putI16(int value) {
        const auto u = static_cast<unsigned>(value) & 0xffffu;
        putU8(u);
        putU8(u >> 8);
    }
    void putFloat(double value) {
        const auto f = static_cast<float>(value);
        std::uint32_t bits;
        std::memcpy(&bits, &f, sizeof bits);
        for (int k = 0; k < 4; ++k) putU8(static_cast<unsigned>(bits >> (8 * k)));
    }
    void putText(const std::string& text, std::size_t width) {
        for (std::size_t k = 0; k < width; ++k)
            putU8(k < text.size() ? static_cast<unsigned char>(text[k]) : ' ');
    }
    void setI16(std::size_t pos, int value) {
        const auto u = static_cast<unsigned>(value) & 0xffffu;
        bytes.at(pos) = static_cast<std::uint8_t>(u & 0xffu);
        bytes.at(pos + 1) = static_cast<std::uint8_t>(u >> 8);
    }
    void setFloat(std::size_t pos, double value) {
        const auto f = static_cast<float>(value);
        std::uint32_t bits;
        std::memcpy(&bits, &f, sizeof bits);
        for (std::size_t k = 0; k < 4; ++k)
            bytes.at(pos + k) = static_cast<std::uint8_t>((bits >> (8 * k)) & 0xffu);
    }
    void padToBlock() {
        while (bytes.size() % kBlockBytes != 0) putU8(0);
    }
};

/// Parameter section entries, linked by their offsets; the last one has offset 0.
class ParameterWriter {
  public:
    void addGroup(int id, const std::string& name, const std::string& description) {
        ByteWriter e;
        e.putI8(static_cast<int>(name.size()));
        e.putI8(-id);
        e.putText(name, name.size());
        e.putI16(0);
        e.putU8(static_cast<unsigned>(description.size()));
        e.putText(description, description.size());
        entries_.push_back(std::move(e.bytes));
    }
    void addInt(int group, const std::string& name, int value) {
        ByteWriter data;
        data.putI16(value);
        addParameter(group, name, 2, {}, data.bytes);
    }
    void addFloat(int group, const std::string& name, double value) {
        addFloats(group, name, {}, {value});
    }
    void addFloats(int group, const std::string& name, const std::vector<int>& dims,
                   const std::vector<double>& values) {
        ByteWriter data;
        for (double v : values) data.putFloat(v);
        addParameter(group, name, 4, dims, data.bytes);
    }
    void addInts(int group, const std::string& name, const std::vector<int>& dims,
                 const std::vector<int>& values) {
        ByteWriter data;
        for (int v : values) data.putI16(v);
        addParameter(group, name, 2, dims, data.bytes);
    }
    void addText(int group, const std::string& name, const std::string& text) {
        ByteWriter data;
        data.putText(text, text.size());
        addParameter(group, name, -1, {static_cast<int>(text.size())}, data.bytes);
    }
    /// Char array [length, count] of strings[first, first + count).
    void addStrings(int group, const std::string& name, const std::vector<std::string>& strings,
                    std::size_t first, std::size_t count) {
        std::size_t length = 1;
        for (std::size_t k = first; k < first + count; ++k)
            length = std::max(length, strings[k].size());
        ByteWriter data;
        for (std::size_t k = first; k < first + count; ++k) data.putText(strings[k], length);
        addParameter(group, name, -1, {static_cast<int>(length), static_cast<int>(count)},
                     data.bytes);
    }
    /// Strings past 255 go to NAME2, NAME3, ...
    void addStringList(int group, const std::string& name,
                       const std::vector<std::string>& strings) {
        const std::size_t chunk = kMaxLabelsPerParameter;
        std::size_t first = 0;
        int k = 1;
        do {
            const std::size_t count = std::min(chunk, strings.size() - first);
            addStrings(group, k == 1 ? name : name + std::to_string(k), strings, first, count);
            first += count;
            ++k;
        } while (first < strings.size());
    }

    /// The section with its 4-byte header, padded to whole blocks.
    std::vector<std::uint8_t> makeSection(std::size_t firstBlock, const std::string& path) const {
        ByteWriter out;
        out.putU8(static_cast<unsigned>(firstBlock));
        out.putU8(kC3dKey);
        out.putU8(0);                   // block count, set below
        out.putU8(kProcessorBase + 1);  // Intel
        for (std::size_t k = 0; k < entries_.size(); ++k) {
            const std::vector<std::uint8_t>& e = entries_[k];
            const std::size_t start = out.bytes.size();
            out.bytes.insert(out.bytes.end(), e.begin(), e.end());
            const auto nameBytes =
                static_cast<std::size_t>(std::abs(static_cast<std::int8_t>(e[0])));
            const std::size_t offsetPos = start + 2 + nameBytes;
            const std::size_t offset =
                k + 1 == entries_.size() ? 0 : e.size() - (offsetPos - start);
            if (offset > 0xffffu) throwC3dError(path, "parameter section", "entry too large");
            out.setI16(offsetPos, static_cast<int>(offset));
        }
        out.putU8(0);  // terminator: zero name length
        out.putU8(0);
        out.padToBlock();
        const std::size_t blocks = out.bytes.size() / kBlockBytes;
        if (blocks > 255)
            throwC3dError(path, "parameter section",
                          std::to_string(blocks) + " blocks, the format allows 255");
        out.bytes[2] = static_cast<std::uint8_t>(blocks);
        return out.bytes;
    }

  private:
    void addParameter(int group, const std::string& name, int type, const std::vector<int>& dims,
                      const std::vector<std::uint8_t>& data) {
        ByteWriter e;
        e.putI8(static_cast<int>(name.size()));
        e.putI8(group);
        e.putText(name, name.size());
        e.putI16(0);
        e.putI8(type);
        e.putU8(static_cast<unsigned>(dims.size()));
        for (int d : dims) e.putU8(static_cast<unsigned>(d));
        e.bytes.insert(e.bytes.end(), data.begin(), data.end());
        e.putU8(0);  // no description
        entries_.push_back(std::move(e.bytes));
    }

    std::vector<std::vector<std::uint8_t>> entries_;
};

void checkWritable(const std::string& path, const C3dFile& file) {
    const std::size_t points = file.labels.size();
    const auto frames = static_cast<Eigen::Index>(file.frameCount());
    if (file.firstFrame < 1 || file.frameCount() < 0 || file.lastFrame > 0xffff)
        throwC3dError(path, "frames",
                      "first/last frame " + std::to_string(file.firstFrame) + "/" +
                          std::to_string(file.lastFrame) + " do not fit the header (1..65535)");
    if (!(file.rate_hz > 0) || !std::isfinite(file.rate_hz))
        throwC3dError(path, "POINT:RATE",
                      "expected a positive rate, got " + formatNumber(file.rate_hz));
    if (points > 32767 || file.points.size() != points)
        throwC3dError(path, "POINT:USED",
                      std::to_string(points) + " labels and " + std::to_string(file.points.size()) +
                          " point arrays (must match, at most 32767)");
    if (!file.residuals.empty() && file.residuals.size() != points)
        throwC3dError(path, "residuals",
                      std::to_string(file.residuals.size()) + " residual rows for " +
                          std::to_string(points) + " points");
    for (std::size_t m = 0; m < points; ++m) {
        if (file.points[m].cols() != frames ||
            (!file.residuals.empty() && file.residuals[m].cols() != frames))
            throwC3dError(path, file.labels[m],
                          "has " + std::to_string(file.points[m].cols()) + " frames, expected " +
                              std::to_string(frames));
        const std::size_t prefix =
            m < file.labelSubjects.size() ? file.labelSubjects[m].size() + 1 : 0;
        if (prefix + file.labels[m].size() > 255)
            throwC3dError(path, file.labels[m], "label longer than 255 characters");
    }
    const int perFrame = file.analogSamplesPerFrame();
    if (file.analog.rows() > 32767 ||
        (file.analog.rows() > 0 && (perFrame < 1 || file.analog.cols() != frames * perFrame)))
        throwC3dError(path, "ANALOG:RATE",
                      "analog array of " + std::to_string(file.analog.cols()) +
                          " samples does not match " + std::to_string(frames) + " frames at " +
                          formatNumber(file.analogRate_hz) + " Hz / " + formatNumber(file.rate_hz) +
                          " Hz");
    if (static_cast<std::size_t>(file.analog.rows()) * static_cast<std::size_t>(perFrame) > 0xffff)
        throwC3dError(path, "ANALOG:USED", "too many analog values per frame for the header");
    if (file.events.size() > 255) throwC3dError(path, "EVENT:USED", "more than 255 events");
}

}  // namespace

void writeC3dFile(const std::string& path, const C3dFile& file) {
    checkWritable(path, file);
    const std::size_t points = file.labels.size();
    const long frames = file.frameCount();
    const int perFrame = file.analogSamplesPerFrame();
    const auto channels = static_cast<std::size_t>(file.analog.rows());
    const std::size_t analogValues = channels * static_cast<std::size_t>(perFrame);
    const double scale =
        -(std::abs(file.scale) > 0 && std::isfinite(file.scale) ? std::abs(file.scale) : 1.0);

    std::vector<std::string> labels(points);
    for (std::size_t m = 0; m < points; ++m) {
        const bool prefixed = m < file.labelSubjects.size() && !file.labelSubjects[m].empty();
        labels[m] = prefixed ? file.labelSubjects[m] + ":" + file.labels[m] : file.labels[m];
    }
    std::vector<std::string> descriptions = file.descriptions;
    descriptions.resize(points);
    std::vector<std::string> analogLabels = file.analogLabels;
    analogLabels.resize(channels);
    const auto perChannel = static_cast<int>(std::min<std::size_t>(channels, 255));

    // Parameters; DATA_START depends on the section size, so build twice.
    const auto makeParameters = [&](int dataStart) {
        ParameterWriter w;
        constexpr int point = 1, analog = 2, event = 3;
        w.addGroup(point, "POINT", "3-D point parameters");
        w.addInt(point, "USED", static_cast<int>(points));
        w.addFloat(point, "SCALE", scale);
        w.addFloat(point, "RATE", file.rate_hz);
        w.addInt(point, "DATA_START", dataStart);
        // At most 0xffff (checkWritable); above 32767 it reads back as unsigned.
        w.addInt(point, "FRAMES", static_cast<int>(frames));
        w.addText(point, "UNITS", file.units);
        w.addStringList(point, "LABELS", labels);
        w.addStringList(point, "DESCRIPTIONS", descriptions);
        w.addGroup(analog, "ANALOG", "analog data parameters");
        w.addInt(analog, "USED", static_cast<int>(channels));
        w.addFloat(analog, "RATE", channels > 0 ? file.analogRate_hz : file.rate_hz);
        w.addStringList(analog, "LABELS", analogLabels);
        w.addFloats(analog, "SCALE", {perChannel},
                    std::vector<double>(static_cast<std::size_t>(perChannel), 1.0));
        w.addInts(analog, "OFFSET", {perChannel},
                  std::vector<int>(static_cast<std::size_t>(perChannel), 0));
        w.addFloat(analog, "GEN_SCALE", 1.0);
        w.addGroup(event, "EVENT", "events");
        w.addInt(event, "USED", static_cast<int>(file.events.size()));
        std::vector<double> times;
        std::vector<std::string> eventLabels, contexts;
        for (const C3dEvent& e : file.events) {
            times.push_back(0);  // minutes
            times.push_back(e.time_s);
            eventLabels.push_back(e.label);
            contexts.push_back(e.context);
        }
        w.addFloats(event, "TIMES", {2, static_cast<int>(file.events.size())}, times);
        w.addStringList(event, "LABELS", eventLabels);
        w.addStringList(event, "CONTEXTS", contexts);
        return w.makeSection(2, path);
    };
    std::vector<std::uint8_t> parameters = makeParameters(0);
    const int dataStart = static_cast<int>(2 + parameters.size() / kBlockBytes);
    parameters = makeParameters(dataStart);

    // Header block.
    ByteWriter out;
    out.bytes.assign(kBlockBytes, 0);
    out.bytes[0] = 2;
    out.bytes[1] = kC3dKey;
    out.setI16(2, static_cast<int>(points));
    out.setI16(4, static_cast<int>(analogValues));
    out.setI16(6, file.firstFrame);
    out.setI16(8, file.lastFrame);
    out.setI16(10, 0);  // maximum interpolation gap
    out.setFloat(12, scale);
    out.setI16(16, dataStart);
    out.setI16(18, perFrame);
    out.setFloat(20, file.rate_hz);
    const int headerEvents = static_cast<int>(
        std::min<std::size_t>(file.events.size(), static_cast<std::size_t>(kMaxHeaderEvents)));
    out.setI16(kHeaderEventKeyByte, static_cast<int>(kHeaderEventKey));
    out.setI16(kHeaderEventCountByte, headerEvents);
    for (int i = 0; i < headerEvents; ++i) {
        const auto k = static_cast<std::size_t>(i);
        out.setFloat(kHeaderEventTimesByte + 4 * k, file.events[k].time_s);
        out.bytes[kHeaderEventFlagsByte + k] = 1;
        const std::string& label = file.events[k].label;
        for (std::size_t c = 0; c < 4; ++c)
            out.bytes[kHeaderEventLabelsByte + 4 * k + c] =
                static_cast<std::uint8_t>(c < label.size() ? label[c] : ' ');
    }
    out.bytes.insert(out.bytes.end(), parameters.begin(), parameters.end());

    // Frames.
    const double resolution = -scale;
    for (Eigen::Index f = 0; f < frames; ++f) {
        for (std::size_t m = 0; m < points; ++m) {
            const Eigen::Vector3d p = file.points[m].col(f);
            if (!p.allFinite()) {
                for (int k = 0; k < 3; ++k) out.putFloat(0);
                out.putFloat(-1);
                continue;
            }
            for (int k = 0; k < 3; ++k) out.putFloat(p(k));
            const double residual = file.residuals.empty() ? 0 : file.residuals[m](f);
            const double steps = std::isfinite(residual) && residual > 0
                                     ? std::min(255.0, std::round(residual / resolution))
                                     : 0.0;
            out.putFloat(steps);
        }
        for (int s = 0; s < perFrame; ++s)
            for (std::size_t c = 0; c < channels; ++c)
                out.putFloat(file.analog(static_cast<Eigen::Index>(c), f * perFrame + s));
    }
    out.padToBlock();

    std::ofstream stream(path, std::ios::binary | std::ios::trunc);
    if (!stream) throwC3dError(path, "", "cannot open the file for writing");
    stream.write(reinterpret_cast<const char*>(out.bytes.data()),
                 static_cast<std::streamsize>(out.bytes.size()));
    if (!stream) throwC3dError(path, "", "write error");
}

}  // namespace jointkin
