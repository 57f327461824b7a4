// Extension libraries: shared libraries that add document types (frame rules,
// angle conventions, ...) to the registry at run time, loaded with
// `jointkin -L lib.so`. An extension defines one entry point with
// JOINTKIN_EXTENSION. Nothing but a status and a message crosses the C
// boundary: the macro catches every exception. An extension is refused unless
// it was built against this very jointkin version (its C++ types must match).
#pragma once

#include <cstddef>
#include <cstdio>
#include <exception>
#include <string>

#include "jointkin/registry.h"
#include "jointkin/version.h"

namespace jointkin {

/// Version of the entry point's C interface; part of the symbol names.
constexpr int kExtensionAbi = 1;

struct ExtensionInfo {
    int abi;              ///< kExtensionAbi the extension was built with
    const char* version;  ///< jointkin version the extension was built against
    const char* name;     ///< the extension's own name, for messages
};

/// Loads the library at `path` and lets it register its types. Throws Error
/// naming the library when it cannot be opened, lacks the entry points, was
/// built for another jointkin, or its registration fails.
void loadExtension(const std::string& path, Registry& registry = Registry::get());

}  // namespace jointkin

#ifndef JOINTKIN_EXTENSION_BUILT_AGAINST
#define JOINTKIN_EXTENSION_BUILT_AGAINST ::jointkin::kVersion
#endif

/// Defines the entry points; REGISTER is a function void(jointkin::Registry&).
#define JOINTKIN_EXTENSION(NAME, REGISTER)                                                     \
    extern "C" const ::jointkin::ExtensionInfo* jointkin_extension_info_v1() {                 \
        static const ::jointkin::ExtensionInfo info{::jointkin::kExtensionAbi,                 \
                                                    JOINTKIN_EXTENSION_BUILT_AGAINST, NAME};   \
        return &info;                                                                          \
    }                                                                                          \
    extern "C" int jointkin_extension_register_v1(::jointkin::Registry* registry, char* error, \
                                                  std::size_t size) noexcept {                 \
        try {                                                                                  \
            REGISTER(*registry);                                                               \
            return 0;                                                                          \
        } catch (const std::exception& e) {                                                    \
            std::snprintf(error, size, "%s", e.what());                                        \
        } catch (...) {                                                                        \
            std::snprintf(error, size, "unknown exception");                                   \
        }                                                                                      \
        return 1;                                                                              \
    }
