// libFuzzer target: the model XML reader (tinyxml2 and the strict model
// checks). The input is the document text; no file is involved, except that
// file= includes resolve against a folder that does not exist.
#include <cstddef>
#include <cstdint>
#include <string>

#include "jointkin/error.h"
#include "jointkin/model_xml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        jointkin::readModelText(text, "/nonexistent-jointkin-fuzz/model.xml");
    } catch (const jointkin::Error&) {
    }
    return 0;
}
