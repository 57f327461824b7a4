// Registration of the built-in document types (private to the library).
#pragma once

#include "jointkin/registry.h"

namespace jointkin {

/// Every built-in type, area by area (builtin_types.cpp); the Registry calls it once.
void registerBuiltinTypes(Registry& registry);

void registerModelTypes(Registry& registry);  // model_types.cpp
void registerSetupTypes(Registry& registry);  // setup_types.cpp
void registerCgmTypes(Registry& registry);    // cgm_types.cpp, from registerModelTypes

}  // namespace jointkin
