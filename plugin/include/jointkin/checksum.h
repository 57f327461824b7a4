// SHA-256 digests for the provenance of input files (OpenSSL's libcrypto).
#pragma once

#include <string>

namespace jointkin {

/// SHA-256 of a file's bytes as lowercase hex, read in blocks of 1 MiB.
/// Throws Error naming the file if it cannot be opened or read.
std::string calcFileSha256(const std::string& path);
/// SHA-256 of a byte string as lowercase hex.
std::string calcSha256(const std::string& bytes);

}  // namespace jointkin
