// SHA-256 of bytes and of files, against digests that do not come from the
// code under test: the FIPS 180-4 examples and `sha256sum` of a file.
#include "jointkin/checksum.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <xxhash.h>

#include <atomic>
#include <string>

#include "jointkin/mat_mapped_trial.h"
#include "support/test_support.h"

namespace jointkin {
namespace {

using test::kSha256Abc;    // FIPS 180-4 examples (csrc.nist.gov, SHA256.pdf and
using test::kSha256Empty;  // SHA2_Additional.pdf), as the next two
const char* const kSha256TwoBlocks =
    "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1";
const char* const kSha256MillionA =
    "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";
// `sha256sum` of the 3 MiB + 17 bytes (i * 131) % 251 that makeLongBytes()
// writes, computed once outside jointkin.
const char* const kSha256LongBytes =
    "c9a30582b8e24db2de2d9341e30096a523e2bcfda4331e6c7c27ccc56d17a419";

// Longer than the file reader's 1 MiB buffer and not a multiple of it, so
// the file is hashed in pieces with a short last one.
std::string makeLongBytes() {
    std::string bytes(3 * (1 << 20) + 17, '\0');
    for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 131) % 251);
    return bytes;
}

TEST(Sha256, MatchesFips180Vectors) {
    EXPECT_EQ(calcSha256("abc"), kSha256Abc);
    EXPECT_EQ(calcSha256(""), kSha256Empty);
    // 448 bits: the padding needs a second block.
    EXPECT_EQ(calcSha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              kSha256TwoBlocks);
    EXPECT_EQ(calcSha256(std::string(1000000, 'a')), kSha256MillionA);
}

TEST(Sha256, FileDigestMatchesSha256sum) {
    const std::string dir = test::makeTestDir();
    test::writeTextFile(dir + "/abc.txt", "abc");
    EXPECT_EQ(calcFileSha256(dir + "/abc.txt"), kSha256Abc);
    test::writeTextFile(dir + "/empty.txt", "");
    EXPECT_EQ(calcFileSha256(dir + "/empty.txt"), kSha256Empty);
    test::writeTextFile(dir + "/million.txt", std::string(1000000, 'a'));
    EXPECT_EQ(calcFileSha256(dir + "/million.txt"), kSha256MillionA);
    const std::string bytes = makeLongBytes();
    test::writeTextFile(dir + "/long.bin", bytes);
    EXPECT_EQ(calcFileSha256(dir + "/long.bin"), kSha256LongBytes);
    EXPECT_EQ(calcSha256(bytes), kSha256LongBytes);
}

// `xxhsum -H2` of the million 'a' and of makeLongBytes(), computed outside jointkin.
const char* const kXxh3MillionA = "a545df8e384a9579b1fd6fae5285c4eb";
const char* const kXxh3LongBytes = "5ad7fe73b969f047e1b611db3cb57201";

TEST(Xxh3, FileDigestMatchesXxhsum) {
    const std::string dir = test::makeTestDir();
    test::writeTextFile(dir + "/abc.txt", "abc");
    EXPECT_EQ(calcFileDigest(dir + "/abc.txt", Checksum::Xxh3), test::kXxh3Abc);
    test::writeTextFile(dir + "/empty.txt", "");
    EXPECT_EQ(calcFileDigest(dir + "/empty.txt", Checksum::Xxh3), test::kXxh3Empty);
    test::writeTextFile(dir + "/million.txt", std::string(1000000, 'a'));
    EXPECT_EQ(calcFileDigest(dir + "/million.txt", Checksum::Xxh3), kXxh3MillionA);
    test::writeTextFile(dir + "/long.bin", makeLongBytes());
    EXPECT_EQ(calcFileDigest(dir + "/long.bin", Checksum::Xxh3), kXxh3LongBytes);
    EXPECT_EQ(calcFileDigest(dir + "/long.bin", Checksum::Sha256), kSha256LongBytes);
    test::expectError([&] { calcFileDigest(dir + "/missing.bin", Checksum::Xxh3); },
                      {dir + "/missing.bin", "cannot open"});
}

// jointkin hashes with its own AVX2 build of XXH3 where the processor has
// AVX2 (support/checksum_avx2.cpp): it must equal Debian's libxxhash.so, the
// reference, on every input length XXH3 treats differently (0-16, 17-128,
// 129-240 bytes, then 64-byte stripes and 1 KiB blocks with a short tail).
TEST(Xxh3, EqualsLibxxhashForEveryLengthClass) {
    std::string bytes(70000, '\0');
    for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 7919) % 253);
    auto reference = [&](size_t n) {
        XXH128_canonical_t c;
        XXH128_canonicalFromHash(&c, XXH3_128bits(bytes.data(), n));
        static const char kHex[] = "0123456789abcdef";
        std::string hex;
        for (unsigned char b : c.digest) {
            hex += kHex[b >> 4];
            hex += kHex[b & 15];
        }
        return hex;
    };
    for (size_t n = 0; n <= 1100; ++n)
        ASSERT_EQ(calcDigest(bytes.data(), n, Checksum::Xxh3), reference(n)) << n << " bytes";
    for (size_t n : {4095u, 4096u, 4097u, 65535u, 65536u, 69999u})
        ASSERT_EQ(calcDigest(bytes.data(), n, Checksum::Xxh3), reference(n)) << n << " bytes";
}

TEST(Sha256, UnreadableFileIsAnErrorNamingIt) {
    const std::string path = test::makeTestDir() + "/missing.bin";
    test::expectError([&] { calcFileSha256(path); }, {path, "cannot open"});
}

// The digest of bytes in memory, and of a file's mapping (how a run hashes a
// trial it reads in place), are the external tools' digests of those bytes.
TEST(Digest, OfBytesAndOfAMappedFileMatchesXxhsumAndSha256sum) {
    const std::string bytes = makeLongBytes();
    EXPECT_EQ(calcDigest(bytes.data(), bytes.size(), Checksum::Xxh3), kXxh3LongBytes);
    EXPECT_EQ(calcDigest(bytes.data(), bytes.size(), Checksum::Sha256), kSha256LongBytes);
    EXPECT_EQ(calcDigest("abc", 3, Checksum::Xxh3), test::kXxh3Abc);
    EXPECT_EQ(calcDigest("", 0, Checksum::Sha256), kSha256Empty);
    const std::string dir = test::makeTestDir();
    test::writeTextFile(dir + "/long.bin", bytes);
    const std::shared_ptr<const MappedFile> file = MappedFile::open(dir + "/long.bin");
    ASSERT_TRUE(file);
    ASSERT_EQ(file->size(), bytes.size());
    EXPECT_EQ(calcDigest(file->data(), file->size(), Checksum::Xxh3), kXxh3LongBytes);
    EXPECT_EQ(calcDigest(file->data(), file->size(), Checksum::Sha256), kSha256LongBytes);
    EXPECT_FALSE(MappedFile::open(dir + "/missing.bin"));
    EXPECT_FALSE(MappedFile::open(dir));           // not a regular file
    test::writeTextFile(dir + "/abc.txt", "abc");  // any regular file, however short
    const std::shared_ptr<const MappedFile> abc = MappedFile::open(dir + "/abc.txt");
    ASSERT_TRUE(abc);
    EXPECT_EQ(abc->calcDigest(Checksum::Xxh3), test::kXxh3Abc);
    test::writeTextFile(dir + "/empty.txt", "");
    EXPECT_FALSE(MappedFile::open(dir + "/empty.txt"));  // nothing to map
}

TEST(Digest, OfAnOpenDescriptorMatchesXxhsumAndSha256sumAndLeavesItsOffset) {
    // How a mapped (large) trial file is hashed: pread from the first byte,
    // in pieces, whatever the descriptor's own offset.
    const std::string dir = test::makeTestDir();
    test::writeTextFile(dir + "/long.bin", makeLongBytes());
    const int fd = ::open((dir + "/long.bin").c_str(), O_RDONLY | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::lseek(fd, 1000, SEEK_SET), 1000);
    EXPECT_EQ(calcFileDigest(fd, dir + "/long.bin", Checksum::Xxh3), kXxh3LongBytes);
    EXPECT_EQ(calcFileDigest(fd, dir + "/long.bin", Checksum::Sha256), kSha256LongBytes);
    EXPECT_EQ(::lseek(fd, 0, SEEK_CUR), 1000);
    ::close(fd);
    test::expectError([&] { calcFileDigest(-1, dir + "/gone.bin", Checksum::Xxh3); },
                      {dir + "/gone.bin", "cannot read the file to checksum it"});
}

TEST(Digest, OfAnOpenDescriptorStopsWhenAskedAndGivesNoDigest) {
    // A digest begun ahead of a run that turns out not to need it is stopped
    // (run/subject_pipeline.h): it gives "" rather than a digest of part of
    // the file, and with the flag down the whole file's digest.
    const std::string dir = test::makeTestDir();
    test::writeTextFile(dir + "/long.bin", makeLongBytes());
    const int fd = ::open((dir + "/long.bin").c_str(), O_RDONLY | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    std::atomic<bool> stop{true};
    EXPECT_EQ(calcFileDigest(fd, dir + "/long.bin", Checksum::Xxh3, &stop), "");
    EXPECT_EQ(calcFileDigest(fd, dir + "/long.bin", Checksum::Sha256, &stop), "");
    stop = false;
    EXPECT_EQ(calcFileDigest(fd, dir + "/long.bin", Checksum::Xxh3, &stop), kXxh3LongBytes);
    ::close(fd);
}

}  // namespace
}  // namespace jointkin
