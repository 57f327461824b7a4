// Array memory: 2 MiB chunks per thread, advised to be huge pages.
#include "jointkin/array_memory.h"

#include <sys/mman.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

namespace jointkin {
namespace {

constexpr std::size_t kChunkBytes = std::size_t{2} << 20;  // one x86-64 huge page
constexpr std::size_t kAlignBytes = 64;
constexpr std::size_t kHeaderBytes = kAlignBytes;

// At the start of every chunk, which is aligned to kChunkBytes: an array of
// a chunk finds its header by rounding its address down.
struct ChunkHeader {
    std::atomic<long> refs;  // arrays in it, + 1 while a thread allocates from it
    std::size_t bytes;       // mapped, a multiple of kChunkBytes
};
static_assert(sizeof(ChunkHeader) <= kHeaderBytes, "the header fits before the first array");

bool shouldAdviseHugePages() {
    static const bool advise = [] {
        const char* value = std::getenv("JOINTKIN_HUGE_PAGES");
        return !(value && std::strcmp(value, "0") == 0);
    }();
    return advise;
}

// A new chunk of `bytes` (a multiple of kChunkBytes) with one reference.
ChunkHeader* mapChunk(std::size_t bytes) {
    const std::size_t span = bytes + kChunkBytes;  // room to align the start
    void* raw = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto at = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t start = (at + kChunkBytes - 1) & ~(kChunkBytes - 1);
    const std::size_t before = start - at, after = span - before - bytes;
    if (before > 0) munmap(raw, before);
    if (after > 0) munmap(reinterpret_cast<void*>(start + bytes), after);
    if (shouldAdviseHugePages())
        madvise(reinterpret_cast<void*>(start), bytes, MADV_HUGEPAGE);  // refused: 4 KiB pages
    auto* chunk = new (reinterpret_cast<void*>(start)) ChunkHeader;
    chunk->refs.store(1, std::memory_order_relaxed);
    chunk->bytes = bytes;
    return chunk;
}

void dropChunk(ChunkHeader* chunk) noexcept {
    if (chunk->refs.fetch_sub(1, std::memory_order_acq_rel) != 1) return;
    const std::size_t bytes = chunk->bytes;
    chunk->~ChunkHeader();
    munmap(chunk, bytes);
}

ChunkHeader* findChunk(void* p) {
    return reinterpret_cast<ChunkHeader*>(reinterpret_cast<std::uintptr_t>(p) & ~(kChunkBytes - 1));
}

// The chunk the calling thread allocates from. Trivially destructible, so a
// release made while the thread's other thread_local objects are destroyed
// (its block buffers among them) still reads it.
struct ThreadChunk {
    ChunkHeader* chunk;
    std::size_t used;  // bytes taken from its start, the header's included
    bool ended;        // the owner below is gone: no chunk is the thread's now
};
thread_local ThreadChunk current{nullptr, 0, false};

// Drops the thread's reference to its chunk when the thread ends; the chunk
// goes once its last array has been released. An array asked for after
// that (by another thread_local object's destructor) gets a chunk of its
// own, which goes with it.
struct ThreadChunkOwner {
    ~ThreadChunkOwner() {
        if (current.chunk) dropChunk(current.chunk);
        current = {nullptr, 0, true};
    }
};
thread_local ThreadChunkOwner owner;

std::size_t roundUp(std::size_t bytes, std::size_t to) {
    return (bytes + to - 1) / to * to;
}

}  // namespace

void* allocateArrayMemory(std::size_t bytes) {
    if (bytes < kChunkArrayBytes) return ::operator new (bytes, std::align_val_t{kAlignBytes});
    const std::size_t need = roundUp(bytes, kAlignBytes);
    ThreadChunk& t = current;
    if (need > kChunkBytes - kHeaderBytes || t.ended)  // a chunk of its own, the array's
        return reinterpret_cast<char*>(mapChunk(roundUp(kHeaderBytes + need, kChunkBytes))) +
               kHeaderBytes;
    if (t.chunk && t.chunk->refs.load(std::memory_order_acquire) == 1)
        t.used = kHeaderBytes;  // all its arrays released: taken again from the start
    if (!t.chunk || t.used + need > kChunkBytes) {
        (void)&owner;  // constructs the thread's owner, which drops the last chunk
        ChunkHeader* fresh = mapChunk(kChunkBytes);
        if (t.chunk) dropChunk(t.chunk);
        t = {fresh, kHeaderBytes, false};
    }
    void* p = reinterpret_cast<char*>(t.chunk) + t.used;
    t.used += need;
    t.chunk->refs.fetch_add(1, std::memory_order_relaxed);
    return p;
}

void releaseArrayMemory(void* p, std::size_t bytes) noexcept {
    if (!p) return;
    if (bytes < kChunkArrayBytes) {
        ::operator delete (p, std::align_val_t{kAlignBytes});
        return;
    }
    ChunkHeader* chunk = findChunk(p);
    ThreadChunk& t = current;
    // The thread's last array: its bytes are the thread's to take again.
    if (chunk == t.chunk && static_cast<char*>(p) + roundUp(bytes, kAlignBytes) ==
                                reinterpret_cast<char*>(chunk) + t.used)
        t.used -= roundUp(bytes, kAlignBytes);
    dropChunk(chunk);
}

}  // namespace jointkin
