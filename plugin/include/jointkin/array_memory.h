// Memory for the arrays a thread sizes once and reuses through a trial: the
// block buffers, the kernel's columns and the staged reads of a block worker.
//
// On this project's 2-core guest a 4 KiB page touched for the first time
// costs 8-10 us (a 4 MiB buffer takes 8.2 ms to fill), and a block worker's
// first block faulted about 250 of them: 2.5-3.3 ms of CPU before its first
// block was done, where the same block again took 0.15 ms. A 2 MiB huge page
// is one fault: the same 4 MiB took 0.18-0.33 ms (docs/data-path.md, "Ninth
// pass"). So arrays of 16 KiB and more are cut from 2 MiB chunks, aligned to
// 2 MiB and advised MADV_HUGEPAGE, one chunk at a time per thread; smaller
// ones come from operator new (aligned to 64 bytes too). Where the kernel
// gives no huge pages the chunk is faulted 4 KiB at a time, as malloc's
// memory would be.
//
// Allocating is the calling thread's; releasing may happen on any thread. A
// chunk is returned to the kernel when its last array is released and its
// thread has moved to another chunk or ended. An array released last in its
// chunk gives its bytes back to its thread, and a chunk whose arrays are all
// released is reused from its start: sizes that come and go do not eat
// chunks. Bytes released in the middle of a chunk come back only when the
// whole chunk is released, and one array kept keeps its chunk: the memory
// suits arrays a thread sizes once and reuses, as the block buffers are; a
// copy of a block, made on another thread, is cut from that thread's chunk.
// JOINTKIN_HUGE_PAGES=0 in the environment leaves out the advice.
#pragma once

#include <cstddef>
#include <vector>

namespace jointkin {

/// Arrays of at least this many bytes come from the thread's chunk.
constexpr std::size_t kChunkArrayBytes = std::size_t{16} << 10;

/// `bytes` of memory aligned to 64 bytes (throws std::bad_alloc). Give it
/// back with releaseArrayMemory() and the same `bytes`.
void* allocateArrayMemory(std::size_t bytes);
/// Gives back what allocateArrayMemory(bytes) returned.
void releaseArrayMemory(void* p, std::size_t bytes) noexcept;

/// A std::allocator-like allocator of array memory.
template <class T>
class ArrayAllocator {
  public:
    using value_type = T;
    ArrayAllocator() noexcept = default;
    template <class U>
    ArrayAllocator(const ArrayAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) { return static_cast<T*>(allocateArrayMemory(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { releaseArrayMemory(p, n * sizeof(T)); }
    friend bool operator==(const ArrayAllocator&, const ArrayAllocator&) { return true; }
    friend bool operator!=(const ArrayAllocator&, const ArrayAllocator&) { return false; }
};

/// A vector whose elements are array memory.
template <class T>
using ArrayVector = std::vector<T, ArrayAllocator<T>>;

}  // namespace jointkin
