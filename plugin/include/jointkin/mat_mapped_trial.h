// An uncompressed MATLAB v5 trial read in place: each tile of the kernel takes
// its markers from the file's x, y and z columns, converted on the way, out
// of a reused buffer holding a small file, or a block of a large one read
// from the page cache (docs/data-path.md). No buffer of the whole trial's
// markers is made.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "jointkin/checksum.h"
#include "jointkin/marker_columns.h"
#include "jointkin/trial_import.h"

namespace jointkin {

/// A trial file, open for its trial and its digest. A small one (under
/// 8 MiB: a batch's subjects) is read whole into a buffer that the next file
/// reuses, and both read it there. A large one is mapped read-only from the
/// page cache for its headers and its time column, and its markers and its
/// digest are read through the descriptor (readAt) into buffers that are
/// reused. On the machines this runs on a page a process maps or touches for
/// the first time costs 2-12 us: reading the 1 M-frame trial's markers
/// through the mapping took 75-95 ms, through pread 25-31 ms, and a batch of
/// 1.5 MB trials spent more on each new mapping than on reading the bytes
/// into memory it had touched before (docs/data-path.md).
class MappedFile {
  public:
    /// Files under this size are read into a buffer; larger ones are mapped.
    static constexpr size_t kReadWholeBytes = 8 << 20;

    /// `path` open, or nullptr when it cannot be (not a regular file, empty,
    /// mmap refused, or a read failed: the reader then reports it).
    static std::shared_ptr<const MappedFile> open(const std::string& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    const unsigned char* data() const { return static_cast<const unsigned char*>(data_); }
    size_t size() const { return size_; }
    /// True when the bytes are the page cache's, mapped; false when they
    /// were read into a buffer of this process.
    bool isMapped() const { return buffer_.empty(); }
    /// `bytes` bytes at `offset` into `into`: copied from the buffer, or read
    /// through the descriptor of a mapped file. Throws Error naming the file
    /// when the read fails or comes short (the file was truncated).
    void readAt(void* into, size_t bytes, std::uint64_t offset) const;
    /// calcFileDigest() of the bytes: from the buffer, or read through the
    /// descriptor of a mapped file ("" once `*stop` is true, as there).
    std::string calcDigest(Checksum checksum, const std::atomic<bool>* stop = nullptr) const;

  private:
    MappedFile(void* data, size_t size, int fd, std::string path)
        : data_(data), size_(size), fd_(fd), path_(std::move(path)) {}
    MappedFile(std::vector<unsigned char> buffer, size_t size, std::string path)
        : data_(buffer.data()), size_(size), path_(std::move(path)), buffer_(std::move(buffer)) {}
    void* data_;
    size_t size_;
    int fd_ = -1;  ///< open while mapped
    std::string path_;
    std::vector<unsigned char> buffer_;  ///< the bytes when read, empty when mapped
};

/// A .mat v5 trial imported by `spec` whose markers stay in the mapped file.
/// fillColumns() gives exactly the doubles importTrial() would have stored:
/// the unit scale, the NaN rule (a sample with any NaN coordinate is NaN in
/// all three) and the lab-axes rotation computed as the reader and
/// applyLabRotation() compute them; the labels are renamed by the marker map.
class MappedMatTrial final : public MarkerColumnsSource {
  public:
    /// The trial at `path` mapped, or nullptr when the mapped path does not
    /// apply and importTrial() must read it: `spec` asks for a step over the
    /// whole trajectory (gap filling, low-pass), or the file is not an
    /// uncompressed little-endian v5 .mat whose markers are stored as
    /// doubles. Throws the Error importTrial() would throw for a bad file,
    /// unit or marker map.
    static std::unique_ptr<MappedMatTrial> open(const std::string& path, const ImportSpec& spec);
    /// The file open() maps for `path` and `spec`, or nullptr when the mapped
    /// path cannot apply by the file's format or `spec`'s processing alone.
    /// Mapping first lets a caller hash the file while open() reads it.
    static std::shared_ptr<const MappedFile> mapFile(const std::string& path,
                                                     const ImportSpec& spec);
    /// Whether mapFile() can apply by the file's name and `spec`'s
    /// processing alone (it opens nothing).
    static bool readsInPlace(const std::string& path, const ImportSpec& spec);
    /// open() of the file mapFile() mapped (nullptr gives nullptr).
    static std::unique_ptr<MappedMatTrial> open(const std::string& path, const ImportSpec& spec,
                                                std::shared_ptr<const MappedFile> file);
    ~MappedMatTrial() override;
    MappedMatTrial(const MappedMatTrial&) = delete;
    MappedMatTrial& operator=(const MappedMatTrial&) = delete;

    const MarkerTrial& getTrial() const override { return trial_; }
    void fillColumns(int marker, long begin, long count, double* x, double* y,
                     double* z) const override;
    /// Moves getTrial() out (time, unit, labels) for the caller to keep once
    /// the markers are read; the source must not be used after. Its time
    /// column is read in place and keeps the file.
    MarkerTrial releaseTrial() { return std::move(trial_); }

  private:
    MappedMatTrial() = default;
    // The file's values of `marker` for frames [begin, begin + count), read
    // with up to kStageFrames frames from `begin` into this thread's reused
    // buffer (or kept there from an earlier call): x, then y and z one
    // stride further, and the stride.
    std::pair<const double*, long> stageFrames(int marker, long begin, long count) const;

    /// Frames of a marker read at once from a mapped file: one block.
    static constexpr long kStageFrames = 4096;
    /// Fewer frames than this (the cluster check's samples) are read alone.
    static constexpr long kAloneFrames = 64;
    MarkerTrial trial_;                       // no positions
    std::shared_ptr<const MappedFile> file_;  // the whole file
    long serial_ = 0;                         // tells this trial's staged frames apart
    std::vector<std::uint64_t> xAt_;          // per marker the file offset of its x column
    double scale_ = 1;                        // metres per file unit
    Eigen::Matrix3d R_NewOld_;                // the lab-axes rotation
    bool identity_ = true;
};

}  // namespace jointkin
