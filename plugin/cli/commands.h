// Subcommands of the jointkin tool. The tool is thin: parsing arguments and
// printing; all behaviour lives in the library.
#pragma once

#include <string>
#include <vector>

namespace jointkin::cli {

/// Exit codes shared by all subcommands.
enum ExitCode { kExitOk = 0, kExitFailed = 1, kExitUsage = 2, kExitPartial = 3 };

/// `jointkin run ...`; `args` excludes "run". Returns the exit code.
int runRun(const std::vector<std::string>& args, const std::string& commandLine);
void printRunHelp();

/// `jointkin merge -o OUT.h5 IN.h5...`: result files of one model into one.
int runMerge(const std::vector<std::string>& args, const std::string& commandLine);

/// `jointkin print-xml <Type>`: a commented template of a registered type.
int runPrintXml(const std::vector<std::string>& args);
/// `jointkin info [<Type>]`: the registered types, or one type's properties.
int runInfo(const std::vector<std::string>& args);

/// `jointkin inspect FILE [--csv OUT.csv]`: what a trial file holds.
int runInspect(const std::vector<std::string>& args);

}  // namespace jointkin::cli
