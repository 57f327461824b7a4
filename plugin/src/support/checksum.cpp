// SHA-256 (FIPS 180-4) through libcrypto's EVP interface, which picks the
// processor's SHA extensions when it has them.
#include "jointkin/checksum.h"

#include <openssl/err.h>
#include <openssl/evp.h>

#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "jointkin/error.h"

namespace jointkin {
namespace {

// libcrypto fails here only without memory or a SHA-256 provider: not a user
// mistake, so not an Error.
void check(int status, const char* call) {
    if (status == 1) return;
    char text[256] = "";
    ERR_error_string_n(ERR_get_error(), text, sizeof text);
    throw std::runtime_error(std::string("SHA-256: ") + call + " failed: " + text);
}

class Sha256 {
  public:
    Sha256() : context_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
        if (!context_) throw std::runtime_error("SHA-256: EVP_MD_CTX_new failed");
        check(EVP_DigestInit_ex(context_.get(), EVP_sha256(), nullptr), "EVP_DigestInit_ex");
    }
    void update(const void* data, size_t size) {
        check(EVP_DigestUpdate(context_.get(), data, size), "EVP_DigestUpdate");
    }
    std::string finish() {
        unsigned char digest[EVP_MAX_MD_SIZE];
        unsigned size = 0;
        check(EVP_DigestFinal_ex(context_.get(), digest, &size), "EVP_DigestFinal_ex");
        static const char kHex[] = "0123456789abcdef";
        std::string hex;
        for (unsigned i = 0; i < size; ++i) {
            hex += kHex[digest[i] >> 4];
            hex += kHex[digest[i] & 15];
        }
        return hex;
    }

  private:
    std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> context_;
};

}  // namespace

std::string calcSha256(const std::string& bytes) {
    Sha256 hash;
    hash.update(bytes.data(), bytes.size());
    return hash.finish();
}

std::string calcFileSha256(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorContext{path, 0, "", -1}, "cannot open the file to checksum it");
    Sha256 hash;
    std::vector<char> buffer(1 << 20);  // one buffer for the whole file
    while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        hash.update(buffer.data(), static_cast<size_t>(in.gcount()));
    }
    if (in.bad()) throw Error(ErrorContext{path, 0, "", -1}, "cannot read the file to checksum it");
    return hash.finish();
}

}  // namespace jointkin
