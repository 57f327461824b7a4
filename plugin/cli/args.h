// The command line through CLI11: one help layout for every subcommand, one
// kind of usage error, and the option kinds several subcommands share.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "jointkin/units.h"

namespace jointkin::cli {

/// A command line that cannot run. main() prints it with the subcommand's
/// name and a pointer to its --help, and exits with kExitUsage.
class UsageError : public CLI::ParseError {
  public:
    explicit UsageError(const std::string& message)
        : CLI::ParseError("UsageError", message, CLI::ExitCodes::ValidationError) {}
};

/// Sets up the help layout of the tool on `app`: "usage: " and `usage`, then
/// `description`, the options, the commands and the footer. Subcommands added
/// after it by addCommand() take the same layout and option defaults.
void setUpHelp(CLI::App& app, const std::string& usage, const std::string& description);

/// Adds the subcommand `name`: `summary` is its line in `jointkin --help`,
/// `usage` and `description` (see setUpHelp) open its own --help.
CLI::App* addCommand(CLI::App& app, const std::string& name, const std::string& summary,
                     const std::string& usage, const std::string& description);

/// `--units mm|cm|m`: the unit of files that declare none.
CLI::Option* addLengthUnitOption(CLI::App& command, std::optional<LengthUnit>& unit,
                                 const std::string& description);

/// `text` as a whole decimal number ("12", not "12x", "0x10" or " 12");
/// nullopt if it is not one or does not fit an int.
std::optional<int> parseWholeNumber(const std::string& text);

/// The trial file formats for the help texts, one line each, from the
/// format table (trialFormats()).
std::string describeTrialFormatsForHelp();

}  // namespace jointkin::cli
