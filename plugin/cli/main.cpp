// jointkin: motion-capture markers to anatomical joint angles.
#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "jointkin/error.h"
#include "jointkin/extension.h"
#include "jointkin/version.h"

namespace {

using jointkin::cli::kExitFailed;
using jointkin::cli::kExitOk;
using jointkin::cli::kExitUsage;

const char* const kFooter =
    "Exit status: 0 when every subject is done; 3 when some subjects failed (each\n"
    "is recorded in the file with its error); 1 when nothing was done or the run\n"
    "could not start; 2 on a usage error; 130 or 143 when Ctrl-C or SIGTERM stopped\n"
    "it (finished subjects are kept for a rerun to take).\n"
    "Documentation: README.md, docs/hdf5-layout.md.\n";

// Reports a usage error on stderr as "jointkin CMD: what (see jointkin CMD
// --help)". Arguments left over come first, so an unknown option is named
// even when a required one is missing too.
void reportUsageError(const CLI::App& app, const CLI::ParseError& error) {
    const std::vector<CLI::App*> chosen = app.get_subcommands();
    const std::string name = chosen.empty() ? "jointkin" : "jointkin " + chosen.front()->get_name();
    std::string what = error.what();
    const size_t colon = what.find(':');  // CLI11: "--units: 1 required mm|cm|m missing"
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&error) && colon != std::string::npos &&
        what.size() > 8 && what.compare(what.size() - 8, 8, " missing") == 0)
        what = "option " + what.substr(0, colon) + " needs a value";
    const std::vector<std::string> extras = app.remaining(true);
    if (!extras.empty()) {
        const auto isOption = [](const std::string& a) { return a.size() > 1 && a[0] == '-'; };
        const auto option = std::find_if(extras.begin(), extras.end(), isOption);
        if (option != extras.end())
            what = "unknown option '" + *option + "'";
        else if (chosen.empty())
            what = "unknown command '" + extras.front() + "'";
        else
            what = "unexpected argument '" + extras.front() + "'";
    }
    std::fprintf(stderr, "%s: %s (see %s --help)\n", name.c_str(), what.c_str(), name.c_str());
}

}  // namespace

int main(int argc, char** argv) {
    // Subjects and trials come and go in turn, each with buffers of tens of
    // megabytes. Keeping freed memory in the heap for the next one, instead of
    // handing it back to the system and faulting fresh zeroed pages in again,
    // halves the time of a batch (scripts/bench_batch.py).
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    std::string commandLine = "jointkin";
    for (int i = 1; i < argc; ++i) commandLine += std::string(" ") + argv[i];

    CLI::App app;
    app.name("jointkin");
    jointkin::cli::setUpHelp(app,
                             "jointkin [--help] [--version] [-L lib.so ...] <command> [options]",
                             std::string("jointkin ") + jointkin::kVersion +
                                 " - motion-capture markers to anatomical joint angles.\n"
                                 "Each command has its own help: jointkin <command> --help.\n");
    app.set_version_flag("--version", std::string("jointkin ") + jointkin::kVersion, "the version");
    std::vector<std::string> libraries;
    app.add_option("-L,--library", libraries,
                   "load an extension library that registers more\ntypes (repeatable)")
        ->type_name("lib.so")
        ->allow_extra_args(false);
    app.footer(kFooter);
    app.require_subcommand(0, 1);
    const std::vector<jointkin::cli::Command> commands = {
        jointkin::cli::addRunCommand(app, commandLine),
        jointkin::cli::addInspectCommand(app),
        jointkin::cli::addMergeCommand(app, commandLine),
        jointkin::cli::addPrintXmlCommand(app),
        jointkin::cli::addInfoCommand(app),
    };
    const CLI::App* help = app.add_subcommand("help")->group("");  // as --help, unlisted

    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {  // --help or --version
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        reportUsageError(app, e);
        return kExitUsage;
    }
    const std::vector<CLI::App*> chosen = app.get_subcommands();
    if (chosen.empty() || chosen.front() == help) {
        std::printf("%s", app.help().c_str());
        return chosen.empty() ? kExitUsage : kExitOk;
    }
    try {
        for (const std::string& library : libraries) jointkin::loadExtension(library);
        for (const jointkin::cli::Command& command : commands)
            if (command.app == chosen.front()) return command.run();
    } catch (const jointkin::Error& e) {
        std::fprintf(stderr, "jointkin: error: %s\n", e.what());
    } catch (const std::filesystem::filesystem_error& e) {  // the library turns these into Error
        std::fprintf(stderr, "jointkin: error: %s: %s; check that it exists and may be read\n",
                     e.path1().c_str(), e.code().message().c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "jointkin: internal error: %s\n", e.what());
    }
    return kExitFailed;
}
