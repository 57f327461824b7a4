#include "args.h"

#include <charconv>
#include <memory>
#include <vector>

#include "jointkin/trial_io.h"

namespace jointkin::cli {
namespace {

// CLI11's formatter with the usage lines first and options as "-j, --jobs N".
class HelpFormatter : public CLI::Formatter {
  public:
    HelpFormatter(std::string usage, std::string description)
        : usage_(std::move(usage)), description_(std::move(description)) {
        column_width(25);
    }
    std::string make_help(const CLI::App* app, std::string,
                          CLI::AppFormatMode mode) const override {
        std::string help = "usage: " + usage_ + "\n\n" + description_ + listOptions(*app) +
                           make_subcommands(app, mode);
        const std::string footer = make_footer(app);
        return footer.empty() ? help : help + "\n" + footer;
    }
    // "-j, --jobs" rather than "-j,--jobs".
    std::string make_option_name(const CLI::Option* option, bool positional) const override {
        std::string name = CLI::Formatter::make_option_name(option, positional);
        for (size_t at = name.find(','); at != std::string::npos; at = name.find(',', at + 2))
            name.replace(at, 1, ", ");
        return name;
    }
    // The value's name only: repetition and requirement are in the usage.
    std::string make_option_opts(const CLI::Option* option) const override {
        return option->get_type_size() != 0 ? " " + option->get_type_name() : "";
    }

  private:
    // Each group of options under its name (positionals are in the usage).
    std::string listOptions(const CLI::App& app) const {
        std::string out;
        for (const std::string& group : app.get_groups()) {
            const std::vector<const CLI::Option*> options =
                app.get_options([&group](const CLI::Option* option) {
                    return option->get_group() == group && option->nonpositional();
                });
            if (group.empty() || options.empty()) continue;
            out += "\n" + group + ":\n";
            for (const CLI::Option* option : options) out += make_option(option, false);
        }
        return out;
    }

    std::string usage_, description_;
};

}  // namespace

void setUpHelp(CLI::App& app, const std::string& usage, const std::string& description) {
    app.formatter(std::make_shared<HelpFormatter>(usage, description));
    app.option_defaults()->group("options");
    app.set_help_flag("-h,--help", "this text");
}

CLI::App* addCommand(CLI::App& app, const std::string& name, const std::string& summary,
                     const std::string& usage, const std::string& description) {
    CLI::App* command = app.add_subcommand(name, summary);
    command->group("commands");
    command->formatter(std::make_shared<HelpFormatter>(usage, description));
    command->footer("");                               // the exit statuses are in jointkin --help
    command->set_help_flag("-h,--help", "this text");  // again, now in the group "options"
    return command;
}

CLI::Option* addLengthUnitOption(CLI::App& command, std::optional<LengthUnit>& unit,
                                 const std::string& description) {
    return command
        .add_option_function<std::string>(
            "--units",
            [&unit](const std::string& text) {
                unit = parseLengthUnit(text);
                if (!unit) throw UsageError("--units '" + text + "' is not mm, cm or m");
            },
            description)
        ->type_name("mm|cm|m");
}

std::optional<int> parseWholeNumber(const std::string& text) {
    int value = 0;
    const char* end = text.data() + text.size();
    const auto [stop, error] = std::from_chars(text.data(), end, value);
    if (text.empty() || error != std::errc() || stop != end) return std::nullopt;
    return value;
}

std::string describeTrialFormatsForHelp() {
    std::string text = "Trial files:";
    for (const TrialFormatInfo& format : trialFormats()) {
        std::string extensions;
        for (const std::string& e : format.extensions)
            extensions += (extensions.empty() ? "" : ", ") + e;
        text += "\n  " + extensions + "  " + format.name;
        if (!format.details.empty()) text += ": " + format.details;
    }
    return text;
}

}  // namespace jointkin::cli
