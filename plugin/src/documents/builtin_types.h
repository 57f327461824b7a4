// Registration of the built-in document types (private to the library).
#pragma once

#include "jointkin/registry.h"

namespace jointkin {

void registerModelTypes(Registry& registry);  // model_xml.cpp
void registerSetupTypes(Registry& registry);  // setup.cpp

}  // namespace jointkin
