// jointkin print-xml <Type> and jointkin info [<Type>]: the registry, read.
#include <cstdio>

#include "commands.h"
#include "jointkin/registry.h"

namespace jointkin::cli {
namespace {
const TypeInfo* findTypeOrComplain(const std::string& name) {
    const TypeInfo* type = Registry::get().find(name);
    if (!type)
        std::fprintf(stderr,
                     "jointkin: no type '%s' is registered (jointkin info lists them; types from "
                     "extension libraries need -L lib.so)\n",
                     name.c_str());
    return type;
}
}  // namespace

int runPrintXml(const std::vector<std::string>& args) {
    if (args.size() != 1 || args[0] == "--help") {
        std::fprintf(args.size() == 1 ? stdout : stderr,
                     "usage: jointkin [-L lib.so ...] print-xml <Type>\n"
                     "Prints a commented template of a registered type; fill in the required "
                     "(empty) values and it is a valid document.\n");
        return args.size() == 1 ? kExitOk : kExitUsage;
    }
    const TypeInfo* type = findTypeOrComplain(args[0]);
    if (!type) return kExitFailed;
    std::printf("%s", printTemplate(*type, Registry::get()).c_str());
    return kExitOk;
}

int runInfo(const std::vector<std::string>& args) {
    if (args.size() > 1 || (args.size() == 1 && args[0] == "--help")) {
        std::fprintf(args.size() == 1 ? stdout : stderr,
                     "usage: jointkin [-L lib.so ...] info [<Type>]\n"
                     "Lists the registered types, or one type's properties and children.\n");
        return args.size() == 1 ? kExitOk : kExitUsage;
    }
    if (args.empty()) {
        std::printf("%s", printTypeInfo(Registry::get()).c_str());
        return kExitOk;
    }
    const TypeInfo* type = findTypeOrComplain(args[0]);
    if (!type) return kExitFailed;
    std::printf("%s", printTypeInfo(*type).c_str());
    return kExitOk;
}

}  // namespace jointkin::cli
