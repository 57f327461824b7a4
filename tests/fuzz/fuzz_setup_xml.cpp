// libFuzzer target: the setup XML reader (tinyxml2, the strict setup checks,
// subject patterns, and the models a setup names). The input is the text of
// a setup file written to <work>/config/setup.xml, where <work> is a
// temporary folder whose models/ and examples/ are links to the source
// tree's, so the relative paths of config/example_*.xml resolve and the
// reader gets past the files it names to the rest of the document.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "jointkin/error.h"
#include "jointkin/setup.h"

namespace fs = std::filesystem;

namespace {

fs::path makeWorkFolder() {
    const fs::path work =
        fs::temp_directory_path() / ("jointkin-fuzz-setup-" + std::to_string(::getpid()));
    fs::remove_all(work);
    fs::create_directories(work / "config");
    const fs::path source = JOINTKIN_SOURCE_DIR;
    fs::create_directory_symlink(source / "models", work / "models");
    fs::create_directory_symlink(source / "examples", work / "examples");
    return work;
}

const fs::path& setupPath() {
    static const fs::path path = makeWorkFolder() / "config" / "setup.xml";
    return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    {
        std::ofstream out(setupPath(), std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        jointkin::readSetupFile(setupPath().string());
    } catch (const jointkin::Error&) {
    }
    return 0;
}
