// SHA-256 (FIPS 180-4) through libcrypto's SHA256_* functions, which pick the
// processor's SHA extensions when it has them, and XXH3-128: built for AVX2
// where the processor has it (checksum_avx2.cpp), else through libxxhash.
//
// Not through libcrypto's EVP interface: every run hashes its model, and
// EVP's first digest loads the configuration file and fetches the default
// provider, 2.6 ms of each process (hyperfine, a one-digest program: 4.3 ms
// against 1.7 ms; an empty program 1.5 ms), where the whole 1 M-frame run
// is 0.1 s. SHA256_* are the same code without that. OpenSSL 3 marks them
// deprecated in favour of EVP; OPENSSL_SUPPRESS_DEPRECATED keeps the
// warning out.
#define OPENSSL_SUPPRESS_DEPRECATED
#include "jointkin/checksum.h"

#include <openssl/sha.h>
#include <xxhash.h>

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "jointkin/error.h"
#include "support/bulk_math.h"
#include "support/file_io.h"
#include "support/input_file.h"
#include "support/xxh3_avx2.h"

namespace jointkin {
namespace {

std::string toHex(const unsigned char* bytes, size_t size) {
    static const char kHex[] = "0123456789abcdef";
    std::string hex;
    for (size_t i = 0; i < size; ++i) {
        hex += kHex[bytes[i] >> 4];
        hex += kHex[bytes[i] & 15];
    }
    return hex;
}

// Hands the bytes of `path` to `use` in pieces of 128 KiB, through one buffer
// on the stack: it stays in the core's cache, and a thread's stack is reused
// (glibc keeps the stacks of joined threads), so no piece of it is fresh
// memory. An earlier 1 MiB std::vector was zeroed and faulted in for every
// file, which cost more than hashing the file.
template <class Use>
void readFile(const std::string& path, Use use) {
    checkInputFile(path, InputKind::Trial);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorContext{path, 0, "", -1}, "cannot open the file to checksum it");
    char buffer[1 << 17];
    while (in) {
        in.read(buffer, static_cast<std::streamsize>(sizeof buffer));
        use(buffer, static_cast<size_t>(in.gcount()));
    }
    if (in.bad()) throw Error(ErrorContext{path, 0, "", -1}, "cannot read the file to checksum it");
}

// The same from the open descriptor `fd` (named `path` in errors), from its
// first byte to its end, with pread; false when `*stop` ended it first.
template <class Use>
bool readDescriptor(int fd, const std::string& path, const std::atomic<bool>* stop, Use use) {
    char buffer[1 << 17];
    for (std::uint64_t at = 0;;) {
        if (stop && stop->load(std::memory_order_relaxed)) return false;
        const long n = readSome(fd, buffer, sizeof buffer, at);
        if (n < 0)
            throw Error(
                ErrorContext{path, 0, "", -1},
                std::string("cannot read the file to checksum it: ") + std::strerror(errno));
        if (n == 0) return true;
        use(buffer, static_cast<size_t>(n));
        at += static_cast<std::uint64_t>(n);
    }
}

class Sha256 {
  public:
    Sha256() { SHA256_Init(&context_); }
    void update(const void* data, size_t size) { SHA256_Update(&context_, data, size); }
    std::string finish() {
        unsigned char digest[SHA256_DIGEST_LENGTH];
        SHA256_Final(digest, &context_);
        return toHex(digest, sizeof digest);
    }

  private:
    SHA256_CTX context_;
};

}  // namespace

const char* toString(Checksum checksum) {
    return checksum == Checksum::Sha256 ? "sha256" : "xxh3";
}

std::optional<Checksum> parseChecksum(const std::string& text) {
    if (text == "xxh3") return Checksum::Xxh3;
    if (text == "sha256") return Checksum::Sha256;
    return std::nullopt;
}

namespace {

// XXH3-128 of the bytes `feed` hands to its argument, as canonical hex.
template <class Feed>
std::string calcXxh3(Feed feed) {
    if (hasAvx2()) {
        Xxh3Avx2 hash;
        feed([&](const void* data, size_t size) { hash.update(data, size); });
        unsigned char digest[16];
        hash.finish(digest);
        return toHex(digest, sizeof digest);
    }
    std::unique_ptr<XXH3_state_t, XXH_errorcode (*)(XXH3_state_t*)> state(XXH3_createState(),
                                                                          XXH3_freeState);
    if (!state || XXH3_128bits_reset(state.get()) != XXH_OK)
        throw std::runtime_error("XXH3: cannot create a hash state");
    feed([&](const void* data, size_t size) { XXH3_128bits_update(state.get(), data, size); });
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical, XXH3_128bits_digest(state.get()));
    return toHex(canonical.digest, sizeof canonical.digest);
}

// `checksum` of the bytes `feed` hands to its argument, as hex.
template <class Feed>
std::string calcDigestOf(Checksum checksum, Feed feed) {
    if (checksum == Checksum::Xxh3) return calcXxh3(feed);
    Sha256 hash;
    feed([&](const void* data, size_t size) { hash.update(data, size); });
    return hash.finish();
}

}  // namespace

std::string calcSha256(const std::string& bytes) {
    return calcDigest(bytes.data(), bytes.size(), Checksum::Sha256);
}

std::string calcFileSha256(const std::string& path) {
    return calcFileDigest(path, Checksum::Sha256);
}

std::string calcFileDigest(const std::string& path, Checksum checksum) {
    return calcDigestOf(checksum, [&](auto update) { readFile(path, update); });
}

std::string calcFileDigest(int fd, const std::string& path, Checksum checksum,
                           const std::atomic<bool>* stop) {
    bool whole = true;
    std::string digest = calcDigestOf(
        checksum, [&](auto update) { whole = readDescriptor(fd, path, stop, update); });
    return whole ? digest : std::string();
}

std::string calcDigest(const void* data, size_t size, Checksum checksum) {
    return calcDigestOf(checksum, [&](auto update) { update(data, size); });
}

}  // namespace jointkin
