// Array memory (jointkin/array_memory.h): the block buffers' huge-page
// chunks. Arrays are aligned and apart, bytes given back are taken again,
// and a chunk goes back to the kernel once its arrays are released and its
// thread has ended, whichever thread releases them. Whether the kernel backs
// a chunk with huge pages is its choice; that it was asked is read from
// /proc/self/smaps.
#include "jointkin/array_memory.h"

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace jointkin {
namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;

std::uintptr_t address(const void* p) {
    return reinterpret_cast<std::uintptr_t>(p);
}

// Whether the page holding `p` is mapped in this process (mincore refuses
// an unmapped range with ENOMEM).
bool isMapped(const void* p) {
    const long page = sysconf(_SC_PAGESIZE);
    void* start = reinterpret_cast<void*>(address(p) & ~static_cast<std::uintptr_t>(page - 1));
    unsigned char resident = 0;
    return mincore(start, static_cast<std::size_t>(page), &resident) == 0 || errno != ENOMEM;
}

// The VmFlags line of the mapping that holds `p`, from /proc/self/smaps.
std::string findVmFlags(const void* p) {
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    bool inside = false;
    while (std::getline(smaps, line)) {
        // A mapping's first line: "from-to perms offset dev inode path".
        std::istringstream fields(line);
        std::string range;
        fields >> range;
        const auto dash = range.find('-');
        if (dash != std::string::npos &&
            range.find_first_not_of("0123456789abcdef-") == std::string::npos) {
            const unsigned long from = std::stoul(range.substr(0, dash), nullptr, 16);
            const unsigned long to = std::stoul(range.substr(dash + 1), nullptr, 16);
            inside = address(p) >= from && address(p) < to;
        } else if (inside && line.rfind("VmFlags:", 0) == 0) {
            return line;
        }
    }
    return "";
}

std::string readThpMode() {
    std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string text;
    std::getline(f, text);
    return text;
}

TEST(ArrayMemory, LargeArraysAreAlignedApartAndKeepTheirBytes) {
    std::vector<std::pair<unsigned char*, std::size_t>> arrays;
    for (std::size_t bytes : {std::size_t{24}, std::size_t{1000}, kChunkArrayBytes - 8,
                              kChunkArrayBytes, std::size_t{100000}, std::size_t{700} << 10,
                              std::size_t{3} * kMiB, kChunkArrayBytes + 1}) {
        auto* p = static_cast<unsigned char*>(allocateArrayMemory(bytes));
        EXPECT_EQ(address(p) % 64, 0u) << bytes;
        std::memset(p, static_cast<int>(arrays.size() + 1), bytes);
        arrays.emplace_back(p, bytes);
    }
    for (size_t i = 0; i < arrays.size(); ++i) {
        const auto [p, bytes] = arrays[i];
        for (size_t j = 0; j < arrays.size(); ++j) {
            if (j == i) continue;  // no two overlap
            EXPECT_TRUE(address(p) + bytes <= address(arrays[j].first) ||
                        address(arrays[j].first) + arrays[j].second <= address(p));
        }
        for (std::size_t b = 0; b < bytes; b += 4093)
            ASSERT_EQ(p[b], i + 1) << "array " << i << " byte " << b;
        ASSERT_EQ(p[bytes - 1], i + 1);
    }
    for (const auto& [p, bytes] : arrays) releaseArrayMemory(p, bytes);
}

TEST(ArrayMemory, BytesReleasedLastAreTakenAgain) {
    void* a = allocateArrayMemory(256 << 10);
    void* b = allocateArrayMemory(256 << 10);
    releaseArrayMemory(b, 256 << 10);
    void* c = allocateArrayMemory(256 << 10);
    EXPECT_EQ(c, b);  // the last array's bytes
    // Released first to last, so that only emptying the chunk gives `a`'s
    // bytes back: every array of the chunk released, it is taken from its
    // start again, and sizes that come and go do not eat chunk after chunk.
    releaseArrayMemory(a, 256 << 10);
    void* held = allocateArrayMemory(256 << 10);
    EXPECT_NE(held, a) << "bytes of a live chunk taken again";  // c still holds the chunk
    releaseArrayMemory(held, 256 << 10);
    releaseArrayMemory(c, 256 << 10);
    void* d = allocateArrayMemory(256 << 10);
    EXPECT_EQ(d, a);
    for (int k = 0; k < 100; ++k) {
        void* e = allocateArrayMemory(1500 << 10);
        EXPECT_EQ(address(e) & ~(2 * kMiB - 1), address(d) & ~(2 * kMiB - 1))
            << "round " << k << ": a new chunk for an array that fits the emptied one";
        releaseArrayMemory(e, 1500 << 10);
        releaseArrayMemory(d, 256 << 10);
        d = allocateArrayMemory(256 << 10);
    }
    releaseArrayMemory(d, 256 << 10);
}

TEST(ArrayMemory, AChunkGoesWhenItsThreadHasEndedAndItsArraysAreReleased) {
    std::vector<void*> arrays;
    std::thread worker([&] {
        for (int k = 0; k < 3; ++k) arrays.push_back(allocateArrayMemory(512 << 10));
    });
    worker.join();
    ASSERT_EQ(arrays.size(), 3u);
    for (void* p : arrays) ASSERT_TRUE(isMapped(p));  // its arrays outlive the thread
    std::memset(arrays[2], 7, 512 << 10);
    releaseArrayMemory(arrays[0], 512 << 10);  // released here, on another thread
    releaseArrayMemory(arrays[1], 512 << 10);
    EXPECT_TRUE(isMapped(arrays[2]));
    releaseArrayMemory(arrays[2], 512 << 10);
    EXPECT_FALSE(isMapped(arrays[2])) << "the chunk of an ended thread stays mapped";
}

TEST(ArrayMemory, AnArrayLargerThanAChunkHasOneOfItsOwn) {
    const std::size_t bytes = 5 * kMiB + 123;
    auto* p = static_cast<unsigned char*>(allocateArrayMemory(bytes));
    std::memset(p, 3, bytes);
    EXPECT_TRUE(isMapped(p + bytes - 1));
    releaseArrayMemory(p, bytes);
    EXPECT_FALSE(isMapped(p));
    EXPECT_FALSE(isMapped(p + bytes - 1));
}

TEST(ArrayMemory, ChunksAreAdvisedToBeHugePages) {
    const std::string mode = readThpMode();
    if (mode.find("[never]") != std::string::npos || mode.empty())
        GTEST_SKIP() << "transparent huge pages are off here: " << mode;
    const char* advice = std::getenv("JOINTKIN_HUGE_PAGES");
    if (advice && std::string(advice) == "0") GTEST_SKIP() << "JOINTKIN_HUGE_PAGES=0";
    void* p = allocateArrayMemory(64 << 10);
    const std::string flags = findVmFlags(p);
    EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;  // VM_HUGEPAGE: MADV_HUGEPAGE given
    releaseArrayMemory(p, 64 << 10);
}

TEST(ArrayMemory, ArrayVectorIsAVector) {
    ArrayVector<double> v(10000, 1.5);
    ArrayVector<double> w = v;
    w.resize(20000, 2.5);
    EXPECT_EQ(v.size(), 10000u);
    EXPECT_EQ(w[9999], 1.5);
    EXPECT_EQ(w[19999], 2.5);
    std::thread([&] { w = ArrayVector<double>(3, 4.0); }).join();  // made on another thread
    EXPECT_EQ(w.size(), 3u);
    EXPECT_EQ(w[2], 4.0);
}

}  // namespace
}  // namespace jointkin
