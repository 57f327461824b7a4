// Subcommands of the jointkin tool. The tool is thin: parsing arguments and
// printing; all behaviour lives in the library.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace jointkin::cli {

/// Exit codes shared by all subcommands.
enum ExitCode { kExitOk = 0, kExitFailed = 1, kExitUsage = 2, kExitPartial = 3 };

/// A subcommand added to the tool, and what runs it once the command line is
/// parsed: it returns the exit code. main() reports the errors it throws
/// (jointkin::Error, UsageError).
struct Command {
    CLI::App* app;
    std::function<int()> run;
};

/// `jointkin run SETUP.xml` or `jointkin run --model ... --out OUT.h5`.
Command addRunCommand(CLI::App& app, const std::string& commandLine);
/// `jointkin merge -o OUT.h5 IN.h5...`: result files of one model into one.
Command addMergeCommand(CLI::App& app, const std::string& commandLine);
/// `jointkin inspect FILE [--csv OUT.csv]`: what a trial file holds.
Command addInspectCommand(CLI::App& app);
/// `jointkin print-xml <Type>`: a commented template of a registered type.
Command addPrintXmlCommand(CLI::App& app);
/// `jointkin info [<Type>]`: the registered types, or one type's properties.
Command addInfoCommand(CLI::App& app);

}  // namespace jointkin::cli
