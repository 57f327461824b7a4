#include "commands.h"
namespace jointkin::cli {
int runInspect(const std::vector<std::string>&) { return kExitFailed; }  // being written
}
