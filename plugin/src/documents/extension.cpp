// Loading extension libraries (extension.h).
#include "jointkin/extension.h"

#include <dlfcn.h>

#include "jointkin/error.h"

namespace jointkin {
namespace {
using InfoFn = const ExtensionInfo* (*)();
using RegisterFn = int (*)(Registry*, char*, std::size_t);
}  // namespace

void loadExtension(const std::string& path, Registry& registry) {
    const ErrorContext where{path, 0, "extension library", -1};
    // Kept loaded for the life of the process: its types are in the registry.
    void* library = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        const char* why = ::dlerror();
        throw Error(where, std::string("cannot load: ") + (why ? why : "unknown reason"));
    }
    const auto info = reinterpret_cast<InfoFn>(::dlsym(library, "jointkin_extension_info_v1"));
    const auto add =
        reinterpret_cast<RegisterFn>(::dlsym(library, "jointkin_extension_register_v1"));
    if (!info || !add)
        throw Error(where,
                    "not a jointkin extension (no jointkin_extension_info_v1 / "
                    "jointkin_extension_register_v1; define them with JOINTKIN_EXTENSION)");
    const ExtensionInfo* i = info();
    if (!i || i->abi != kExtensionAbi || std::string(i->version ? i->version : "") != kVersion)
        throw Error(where, std::string("built against jointkin ") +
                               (i && i->version ? i->version : "?") + " (extension interface " +
                               std::to_string(i ? i->abi : 0) + "), but this is jointkin " +
                               kVersion + " (interface " + std::to_string(kExtensionAbi) +
                               "); rebuild the extension against it");
    char message[1024] = "";
    registry.setOrigin(path);
    const int status = add(&registry, message, sizeof message);
    registry.setOrigin("built-in");
    if (status != 0)
        throw Error(where, std::string("extension '") + (i->name ? i->name : "?") +
                               "' failed to register its types: " + message);
}

}  // namespace jointkin
