// An uncompressed v5 .mat trial read in place (mat_mapped_trial.h): from a
// reused buffer holding the whole file when it is small, else a block at a
// time from the page cache. Layout: MathWorks "MAT-File Format" (version 5), as
// mat_v5_check.cpp walks it; readMatV5Trial() makes every check and reads
// everything but the marker data, this file only finds where each marker's
// data lie.
#include "jointkin/mat_mapped_trial.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>

#include "formats/mat_v5_check.h"
#include "formats/mat_v5_elements.h"
#include "formats/mat_v5_reader.h"
#include "jointkin/array_memory.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"
#include "support/bulk_math.h"
#include "support/file_io.h"
#include "support/input_file.h"
#include "support/numbers.h"

namespace jointkin {
namespace {

constexpr std::uint64_t kHeaderBytes = 128;

/// Buffers kept for the next files: one per subject in flight is enough.
constexpr size_t kPooledBuffers = 4;

/// Buffers of files that are done, for the next files to read into. Each
/// buffer's size() is its capacity, so taking one again writes nothing.
class BufferPool {
  public:
    std::vector<unsigned char> take(size_t bytes) {
        std::lock_guard<std::mutex> lock(mutex_);
        // The smallest that holds `bytes`, else the largest (grown below).
        auto fits = [bytes](const std::vector<unsigned char>& b) { return b.size() >= bytes; };
        auto better = [&](const std::vector<unsigned char>& a,
                          const std::vector<unsigned char>& b) {
            return fits(a) != fits(b) ? fits(a)
                   : fits(a)          ? a.size() < b.size()
                                      : a.size() > b.size();
        };
        const auto best = std::min_element(free_.begin(), free_.end(), better);
        std::vector<unsigned char> buffer;
        if (best != free_.end()) {
            buffer = std::move(*best);
            free_.erase(best);
        }
        if (buffer.size() < bytes) buffer.resize(bytes);
        return buffer;
    }
    void give(std::vector<unsigned char> buffer) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (free_.size() < kPooledBuffers) free_.push_back(std::move(buffer));
    }

  private:
    std::mutex mutex_;
    std::vector<std::vector<unsigned char>> free_;
};

BufferPool& getBufferPool() {
    static BufferPool pool;
    return pool;
}

}  // namespace

std::shared_ptr<const MappedFile> MappedFile::open(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return nullptr;
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size == 0) {
        ::close(fd);
        return nullptr;
    }
    const auto size = static_cast<size_t>(st.st_size);
    if (size < kReadWholeBytes) {
        std::vector<unsigned char> buffer = getBufferPool().take(size);
        const bool read = readFully(fd, buffer.data(), size, 0) == 0;
        ::close(fd);
        if (!read) {
            getBufferPool().give(std::move(buffer));
            return nullptr;
        }
        return std::shared_ptr<const MappedFile>(new MappedFile(std::move(buffer), size, path));
    }
    void* data = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (data == MAP_FAILED) {
        ::close(fd);
        return nullptr;
    }
    return std::shared_ptr<const MappedFile>(new MappedFile(data, size, fd, path));
}

MappedFile::~MappedFile() {
    if (isMapped()) {
        munmap(data_, size_);
        ::close(fd_);
    } else {
        getBufferPool().give(std::move(buffer_));
    }
}

void MappedFile::readAt(void* into, size_t bytes, std::uint64_t offset) const {
    if (offset > size_ || bytes > size_ - offset)
        throw Error({path_, 0, "", -1}, "a read past the end of the file");
    if (bytes == 0) return;  // `into` may be null then (an empty variable's data)
    if (!isMapped()) {
        std::memcpy(into, data() + offset, bytes);
        return;
    }
    if (const int error = readFully(fd_, into, bytes, offset))
        throw Error({path_, 0, "", -1},
                    error < 0 ? std::string("the file got shorter while it was read")
                              : std::string("cannot read the file: ") + std::strerror(error));
}

std::string MappedFile::calcDigest(Checksum checksum, const std::atomic<bool>* stop) const {
    if (!isMapped()) return jointkin::calcDigest(data_, size_, checksum);
    return calcFileDigest(fd_, path_, checksum, stop);
}

bool MappedMatTrial::readsInPlace(const std::string& path, const ImportSpec& spec) {
    const TrialFormatInfo* format = findTrialFormat(path);
    return format && format->read == readMatTrial && spec.processing.gapFillMaxFrames <= 0 &&
           spec.processing.lowpassCutoff_hz <= 0;
}

std::shared_ptr<const MappedFile> MappedMatTrial::mapFile(const std::string& path,
                                                          const ImportSpec& spec) {
    if (!readsInPlace(path, spec)) return nullptr;
    // Refuses a FIFO or device before any open, as the reader does.
    checkInputFile(path, InputKind::Trial);
    return MappedFile::open(path);
}

std::unique_ptr<MappedMatTrial> MappedMatTrial::open(const std::string& path,
                                                     const ImportSpec& spec) {
    return open(path, spec, mapFile(path, spec));
}

std::unique_ptr<MappedMatTrial> MappedMatTrial::open(const std::string& path,
                                                     const ImportSpec& spec,
                                                     std::shared_ptr<const MappedFile> mapping) {
    if (!mapping || mapping->size() < kHeaderBytes) return nullptr;
    // Version 0x0100 written little-endian ("IM"): a v7.3 file says 0x0200.
    const unsigned char* file = mapping->data();
    if (file[124] != 0x00 || file[125] != 0x01 || file[126] != 'I' || file[127] != 'M')
        return nullptr;
    // A compressed or unusual file is declined before the check: importTrial()
    // then reads (and checks) it.
    const std::optional<std::vector<MatV5Variable>> listed =
        listMatV5Variables(file, mapping->size());
    if (!listed) return nullptr;
    std::map<std::string, const MatV5Variable*> variables;
    for (const MatV5Variable& var : *listed) variables.emplace(var.name, &var);

    // Every check of the reader, and the import's renames.
    if (checkMatFileLayout(path, file, mapping->size()) != MatFileFormat::V5) return nullptr;
    TrialReadOptions options;
    options.unit = spec.unit;
    options.unitSource = spec.unitSource;
    std::unique_ptr<MappedMatTrial> mapped(new MappedMatTrial);
    static std::atomic<long> serials{0};
    mapped->serial_ = ++serials;
    options.rate_hz = spec.rate_hz;
    options.rateWhere = spec.rateWhere;
    // `time` read in place too, when it is stored as plain doubles in a
    // mapped file. A small file's buffer goes back to the pool for the next
    // file once its trial is done: its times are read out of it.
    TimeColumn time;
    if (const auto it = variables.find("time"); mapping->isMapped() && it != variables.end() &&
                                                it->second->real.type == miDOUBLE &&
                                                it->second->real.dataAt % alignof(double) == 0)
        time =
            TimeColumn::makeInPlace(reinterpret_cast<const double*>(file + it->second->real.dataAt),
                                    it->second->real.bytes / sizeof(double), mapping);
    mapped->trial_ = readMatV5Trial(path, options, false, time, mapping.get());
    applySetupRate(options, mapped->trial_);
    const size_t n = mapped->trial_.time_s.size();
    for (const std::string& label : mapped->trial_.labels) {
        const auto it = variables.find(label);
        if (it == variables.end() || it->second->real.type != miDOUBLE ||
            it->second->real.bytes != 24 * n || it->second->real.dataAt % alignof(double) != 0)
            return nullptr;
        mapped->xAt_.push_back(it->second->real.dataAt);
    }
    applyMarkerMap(mapped->trial_, spec.markerMap);
    mapped->scale_ = metresPer(mapped->trial_.fileUnit);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) mapped->R_NewOld_(i, j) = spec.R_LabFile[i][j];
    mapped->identity_ = mapped->R_NewOld_ == Eigen::Matrix3d::Identity();
    mapped->file_ = std::move(mapping);
    return mapped;
}

MappedMatTrial::~MappedMatTrial() = default;

std::pair<const double*, long> MappedMatTrial::stageFrames(int marker, long begin,
                                                           long count) const {
    // Per thread, for each marker the kernel asks for, the window of frames
    // last read: the tiles of a block then come from one read per column.
    // Markers the model never asks for are never read.
    // A marker's window is made when it is first asked for, so a thread
    // touches no memory for markers the model never uses.
    struct Stage {
        long serial = 0, capacity = 0;  // frames a marker's window can hold
        std::vector<long> begin, count;
        std::vector<ArrayVector<double>> values;  // [marker]: [x, y, z][capacity]
    };
    thread_local Stage stage;
    const long n = frameCount();
    const size_t markers = xAt_.size();
    if (stage.serial != serial_ || count > stage.capacity) {
        const long capacity = std::max(count, kStageFrames);
        if (capacity != stage.capacity) stage.values.clear();  // windows of another size
        stage.serial = serial_;
        stage.capacity = capacity;
        stage.begin.assign(markers, -1);
        stage.count.assign(markers, 0);
        stage.values.resize(markers);
    }
    const auto m = static_cast<size_t>(marker);
    ArrayVector<double>& window = stage.values[m];
    if (window.empty()) window.resize(3 * static_cast<size_t>(stage.capacity));
    double* values = window.data();
    if (stage.begin[m] < 0 || begin < stage.begin[m] ||
        begin + count > stage.begin[m] + stage.count[m]) {
        stage.begin[m] = -1;  // until its values are read
        const long frames = std::min(stage.capacity, n - begin);
        for (int c = 0; c < 3; ++c)
            file_->readAt(values + c * stage.capacity, static_cast<size_t>(frames) * sizeof(double),
                          xAt_[m] + (c * n + begin) * sizeof(double));
        stage.begin[m] = begin;
        stage.count[m] = frames;
    }
    return {values + (begin - stage.begin[m]), stage.capacity};
}

void MappedMatTrial::fillColumns(int marker, long begin, long count, double* x, double* y,
                                 double* z) const {
    const long n = frameCount();
    const double *fx = x, *fy = y, *fz = z;
    if (!file_->isMapped()) {  // the whole file in memory
        fx = reinterpret_cast<const double*>(file_->data() + xAt_[static_cast<size_t>(marker)]) +
             begin;
        fy = fx + n;
        fz = fx + 2 * n;
    } else if (count < kAloneFrames) {  // a sample: its own reads into the output
        const size_t bytes = static_cast<size_t>(count) * sizeof(double);
        const std::uint64_t at = xAt_[static_cast<size_t>(marker)] + begin * sizeof(double);
        file_->readAt(x, bytes, at);
        file_->readAt(y, bytes, at + n * sizeof(double));
        file_->readAt(z, bytes, at + 2 * n * sizeof(double));
    } else {  // a tile: from the frames this thread has read for its block
        const auto [staged, stride] = stageFrames(marker, begin, count);
        fx = staged;
        fy = fx + stride;
        fz = fy + stride;
    }
    // As readMatTrial() stores a frame (scale, then the NaN rule) and
    // applyLabRotation() then rotates it: the same operations, in order.
    const long vectorised = scaleMarkerColumns(fx, fy, fz, count, scale_, x, y, z);
    for (long f = vectorised; f < count; ++f)
        storeMarkerSample(fx[f], fy[f], fz[f], scale_, x[f], y[f], z[f]);
    if (identity_) return;
    for (long f = 0; f < count; ++f) {
        if (std::isnan(x[f])) continue;
        const Eigen::Vector3d p_Old(x[f], y[f], z[f]);
        const Eigen::Vector3d p_New = R_NewOld_ * p_Old;
        x[f] = p_New[0];
        y[f] = p_New[1];
        z[f] = p_New[2];
    }
}

}  // namespace jointkin
