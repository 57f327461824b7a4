// The built-in document types, one list per document (after OpenSim's
// RegisterTypes_osimCommon.cpp). Registration order is the order of
// `jointkin info`.
#include "documents/builtin_types.h"

namespace jointkin {

void registerBuiltinTypes(Registry& registry) {
    registerModelTypes(registry);
    registerSetupTypes(registry);
}

}  // namespace jointkin
