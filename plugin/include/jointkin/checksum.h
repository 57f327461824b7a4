// Digests of input files, for provenance and for resuming runs: XXH3-128
// (libxxhash) by default, SHA-256 (OpenSSL's libcrypto) where asked.
#pragma once

#include <atomic>
#include <cstddef>
#include <optional>
#include <string>

namespace jointkin {

/// Which digest a run writes for its input files. XXH3-128 is the default:
/// it tells changed files apart as surely as a resume needs (a 128-bit
/// hash; nobody forges motion-capture files) at 20-30 GB/s, where SHA-256
/// runs at 1.5-2 GB/s and took a core for a tenth of a second per 150 MB
/// trial. SHA-256 is for labs whose provenance must be cryptographic.
enum class Checksum { Xxh3, Sha256 };
/// The checksum a setup asks for when it names none.
constexpr Checksum kDefaultChecksum = Checksum::Xxh3;

/// "xxh3" or "sha256": the suffix of the digest attributes (source_xxh3).
const char* toString(Checksum checksum);
/// From "xxh3" or "sha256"; nullopt otherwise.
std::optional<Checksum> parseChecksum(const std::string& text);

/// The digest of a file's bytes as lowercase hex (32 digits for XXH3-128,
/// its canonical big-endian form; 64 for SHA-256). Throws Error naming the
/// file if it cannot be opened or read.
std::string calcFileDigest(const std::string& path, Checksum checksum);

/// The same for the open file `fd`, read from its first byte with pread
/// (its own offset is left alone); `path` names it in errors. Once `*stop`
/// is true (checked every 128 KiB) it returns "" without reading on.
std::string calcFileDigest(int fd, const std::string& path, Checksum checksum,
                           const std::atomic<bool>* stop = nullptr);

/// The digest of `size` bytes at `data` (a file in memory), as calcFileDigest()
/// gives it for a file of those bytes.
std::string calcDigest(const void* data, size_t size, Checksum checksum);

/// SHA-256 of a file's bytes as lowercase hex, read in blocks of 1 MiB.
/// Throws Error naming the file if it cannot be opened or read.
std::string calcFileSha256(const std::string& path);
/// SHA-256 of a byte string as lowercase hex.
std::string calcSha256(const std::string& bytes);

}  // namespace jointkin
