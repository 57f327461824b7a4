// jointkin: motion-capture markers to anatomical joint angles.
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "commands.h"
#include "jointkin/error.h"
#include "jointkin/extension.h"
#include "jointkin/version.h"

namespace {

void printHelp() {
    std::printf(
        "jointkin %s - motion-capture markers to anatomical joint angles\n\n"
        "usage: jointkin [--help] [--version] [-L lib.so ...] <command> [options]\n\n"
        "commands:\n"
        "  run    calibrate on a static trial and compute joint angles of dynamic trials\n"
        "         into an HDF5 file (jointkin run --help)\n"
        "  inspect  labels, frames, rate, units and missing samples of a trial file\n"
        "         (jointkin inspect --help)\n"
        "  merge -o OUT IN...  combine result files (shards) of one model\n"
        "  print-xml <Type>  a commented template of a document type\n"
        "  info [<Type>]     the registered types, or one type's properties\n\n"
        "-L lib.so loads an extension library that registers more types (repeatable).\n"
        "Exit status: 0 on success, 1 when the run failed, 2 on a usage error.\n"
        "Documentation: README.md, docs/hdf5-layout.md, models/README.md.\n",
        jointkin::kVersion);
}

}  // namespace

int main(int argc, char** argv) {
    // Subjects and trials come and go in turn, each with buffers of tens of
    // megabytes. Keeping freed memory in the heap for the next one, instead of
    // handing it back to the system and faulting fresh zeroed pages in again,
    // halves the time of a batch (scripts/bench_batch.py).
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    std::vector<std::string> all(argv + 1, argv + argc);
    std::string commandLine = "jointkin";
    for (const std::string& a : all) commandLine += " " + a;
    // -L lib.so (repeatable, before the command) loads extension libraries.
    std::vector<std::string> args, libraries;
    size_t i = 0;
    for (; i < all.size() && (all[i] == "-L" || all[i] == "--library"); i += 2) {
        if (i + 1 >= all.size()) {
            std::fprintf(stderr, "jointkin: %s needs a library path\n", all[i].c_str());
            return jointkin::cli::kExitUsage;
        }
        libraries.push_back(all[i + 1]);
    }
    args.assign(all.begin() + static_cast<long>(i), all.end());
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
        for (const std::string& library : libraries) jointkin::loadExtension(library);
        const std::vector<std::string> rest(args.begin() + 1, args.end());
        if (command == "run") return jointkin::cli::runRun(rest, commandLine);
        if (command == "inspect") return jointkin::cli::runInspect(rest);
        if (command == "print-xml") return jointkin::cli::runPrintXml(rest);
        if (command == "info") return jointkin::cli::runInfo(rest);
        if (command == "merge") return jointkin::cli::runMerge(rest, commandLine);
    } catch (const jointkin::Error& e) {
        std::fprintf(stderr, "jointkin: error: %s\n", e.what());
        return jointkin::cli::kExitFailed;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "jointkin: internal error: %s\n", e.what());
        return jointkin::cli::kExitFailed;
    }
    std::fprintf(stderr, "jointkin: unknown command '%s' (try jointkin --help)\n", command.c_str());
    return jointkin::cli::kExitUsage;
}
