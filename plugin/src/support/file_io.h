// Whole transfers at an offset of an open file, for the readers and writers
// that use a descriptor directly (pread, pwrite: the file's own offset is
// left alone, so threads may share the descriptor).
#pragma once

#include <cstddef>
#include <cstdint>

namespace jointkin {

/// Reads up to `bytes` at `offset` of `fd` into `into`, again after EINTR:
/// the bytes read (0 at the end of the file), or -1 with errno set.
long readSome(int fd, void* into, std::size_t bytes, std::uint64_t offset);

/// Reads `bytes` at `offset` of `fd` into `into`, again after a short read
/// or EINTR. 0 when every byte was read; the errno of a failed read; -1 when
/// the file ended first.
int readFully(int fd, void* into, std::size_t bytes, std::uint64_t offset);

/// Writes `bytes` from `from` at `offset` of `fd`, again after a short write
/// or EINTR. 0 when every byte was written; the errno of a failed write; -1
/// when a write wrote nothing.
int writeFully(int fd, const void* from, std::size_t bytes, std::uint64_t offset);

}  // namespace jointkin
