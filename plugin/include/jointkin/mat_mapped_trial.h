// An uncompressed MATLAB v5 trial read in place: the file is mapped from the
// page cache and each tile of the kernel takes its markers straight from the
// file's x, y and z columns, converted on the way (docs/data-path.md). No
// buffer of the whole trial's markers is made.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "jointkin/checksum.h"
#include "jointkin/marker_columns.h"
#include "jointkin/trial_import.h"

namespace jointkin {

/// A trial file's bytes in memory, shared by the trial that reads its
/// markers there and the digest that hashes them, so the file is read once.
/// A large file is mapped read-only from the page cache. A small one (under
/// 8 MiB: a batch's subjects) is read whole into a buffer that the next file
/// reuses: on the machines this runs on, a page a process maps or touches
/// for the first time costs 2-12 us, and a batch of 1.5 MB trials spent more
/// on the first touch of each new mapping (and its munmap) than on reading
/// the bytes into memory it had touched before (docs/data-path.md).
class MappedFile {
  public:
    /// `path` in memory, or nullptr when it cannot be (not a regular file,
    /// empty, mmap refused, or a read failed: the reader then reports it).
    static std::shared_ptr<const MappedFile> open(const std::string& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    const unsigned char* data() const { return static_cast<const unsigned char*>(data_); }
    size_t size() const { return size_; }
    /// True when the bytes are the page cache's, mapped; false when they
    /// were read into a buffer of this process.
    bool isMapped() const { return buffer_.empty(); }
    /// calcDigest() of the bytes; afterwards isDigested() is true.
    std::string calcDigest(Checksum checksum) const;
    /// True once calcDigest() has read every byte: pages dropped after that
    /// are not needed again.
    bool isDigested() const { return digested_.load(); }

  private:
    MappedFile(void* data, size_t size) : data_(data), size_(size) {}
    MappedFile(std::vector<unsigned char> buffer, size_t size)
        : data_(buffer.data()), size_(size), buffer_(std::move(buffer)) {}
    void* data_;
    size_t size_;
    std::vector<unsigned char> buffer_;  ///< the bytes when read, empty when mapped
    mutable std::atomic<bool> digested_{false};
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
    /// open() of the file mapFile() mapped (nullptr gives nullptr).
    static std::unique_ptr<MappedMatTrial> open(const std::string& path, const ImportSpec& spec,
                                                std::shared_ptr<const MappedFile> file);
    ~MappedMatTrial() override;
    MappedMatTrial(const MappedMatTrial&) = delete;
    MappedMatTrial& operator=(const MappedMatTrial&) = delete;

    const MarkerTrial& getTrial() const override { return trial_; }
    void fillColumns(int marker, long begin, long count, double* x, double* y,
                     double* z) const override;
    /// Drops the mapped pages of every marker column before `frame`
    /// (madvise MADV_DONTNEED, in steps of kReleaseFrames) once the file has
    /// been digested, so the unmapping of a long trial is spread over its
    /// kernel instead of waiting at its end. A page read again is mapped
    /// again from the page cache: only time, never the values, depends on it.
    void releaseFramesBefore(long frame) const override;
    /// Moves getTrial() out (time, unit, labels) for the caller to keep once
    /// the markers are read; the source must not be used after. Its time
    /// column is read in place and keeps the mapping; the markers' pages are
    /// dropped now if the file has been digested and the trial is long
    /// (kReleaseFrames or more).
    MarkerTrial releaseTrial();

  private:
    MappedMatTrial() = default;
    void dropMarkerPagesBefore(long frame) const;

    static constexpr long kReleaseFrames = 1 << 16;  // 512 KB of each column
    MarkerTrial trial_;                              // no positions
    std::shared_ptr<const MappedFile> file_;         // the whole file
    mutable long releasedBefore_ = 0;                // frames last released, per column
    std::vector<const double*> x_;                   // per marker its x column; y and z follow it
    double scale_ = 1;                               // metres per file unit
    Eigen::Matrix3d R_NewOld_;                       // the lab-axes rotation
    bool identity_ = true;
};

}  // namespace jointkin
