// jointkin: motion-capture markers to anatomical joint angles.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "commands.h"
#include "jointkin/version.h"

namespace {

void printHelp() {
    std::printf(
        "jointkin %s - motion-capture markers to anatomical joint angles\n\n"
        "usage: jointkin [--help] [--version] <command> [options]\n\n"
        "commands:\n"
        "  run    calibrate on a static trial and compute joint angles of dynamic trials\n"
        "         into an HDF5 file (jointkin run --help)\n"
        "  inspect  labels, frames, rate, units and missing samples of a trial file\n"
        "         (jointkin inspect --help)\n\n"
        "Exit status: 0 on success, 1 when the run failed, 2 on a usage error.\n"
        "Documentation: README.md, docs/hdf5-layout.md, models/README.md.\n",
        jointkin::kVersion);
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    std::string commandLine = "jointkin";
    for (const std::string& a : args) commandLine += " " + a;
    if (args.empty()) {
        printHelp();
        return jointkin::cli::kExitUsage;
    }
    const std::string command = args.front();
    if (command == "--help" || command == "-h" || command == "help") {
        printHelp();
        return jointkin::cli::kExitOk;
    }
    if (command == "--version") {
        std::printf("jointkin %s\n", jointkin::kVersion);
        return jointkin::cli::kExitOk;
    }
    try {
        if (command == "run")
            return jointkin::cli::runRun({args.begin() + 1, args.end()}, commandLine);
        if (command == "inspect") return jointkin::cli::runInspect({args.begin() + 1, args.end()});
    } catch (const std::exception& e) {
        std::fprintf(stderr, "jointkin: internal error: %s\n", e.what());
        return jointkin::cli::kExitFailed;
    }
    std::fprintf(stderr, "jointkin: unknown command '%s' (try jointkin --help)\n", command.c_str());
    return jointkin::cli::kExitUsage;
}
