#include "builtin_types.h"
namespace jointkin {
void registerSetupTypes(Registry&) {}
}  // namespace jointkin
