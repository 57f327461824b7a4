// Finding subjects on disk by path patterns (<SubjectPattern>).
#include "documents/subject_patterns.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <regex>

#include "jointkin/document.h"
#include "jointkin/error.h"

namespace jointkin {
namespace {

// The parts of `pattern` (an absolute or setup-relative path with {subject}
// and {trial} fields) as a regex over paths below `base`, the folder before
// the first field.
struct PathPattern {
    std::filesystem::path base;
    std::shared_ptr<const std::regex> regex;
    std::vector<std::string> fields;  // in order of the capture groups
};

// Compiled regexes by expression. Every subject's trial pattern differs only
// in its base when {subject} comes before the folder that holds the first
// other field, as it mostly does: one compile serves them all (the compiles
// were 9 of the 25 profile samples of a 100-subject setup's discovery).
using CompiledPatterns = std::map<std::string, std::shared_ptr<const std::regex>>;

PathPattern makePathPattern(const std::string& pattern, const ErrorContext& where,
                            CompiledPatterns* compiled = nullptr) {
    const size_t firstField = pattern.find('{');
    if (firstField == std::string::npos)
        throw Error(where, "pattern '" + pattern + "' has no {subject} field");
    const size_t slash = pattern.rfind('/', firstField);
    PathPattern p;
    p.base = slash == std::string::npos ? std::filesystem::path(".")
                                        : std::filesystem::path(pattern.substr(0, slash));
    std::string rest = slash == std::string::npos ? pattern : pattern.substr(slash + 1), expression;
    for (size_t i = 0; i < rest.size(); ++i) {
        if (rest[i] == '{') {
            const size_t close = rest.find('}', i);
            const std::string field =
                close == std::string::npos ? "" : rest.substr(i + 1, close - i - 1);
            if (field != "subject" && field != "trial")
                throw Error(where,
                            "pattern '" + pattern + "': only {subject} and {trial} are fields");
            p.fields.push_back(field);
            expression += "([^/]+)";
            i = close;
        } else if (std::string("\\^$.|?*+()[]").find(rest[i]) != std::string::npos) {
            expression += std::string("\\") + rest[i];
        } else {
            expression += rest[i];
        }
    }
    std::shared_ptr<const std::regex>& known = compiled ? (*compiled)[expression] : p.regex;
    if (!known) known = std::make_shared<const std::regex>(expression);
    p.regex = known;
    return p;
}

// The regular files below `base`, as paths relative to it in generic form,
// sorted: a walk of the folder tree.
std::vector<std::string> listFilesBelow(const std::filesystem::path& base) {
    std::vector<std::string> files;
    std::error_code error;
    if (!std::filesystem::is_directory(base, error)) return files;
    std::filesystem::recursive_directory_iterator walk(base, error), end;
    for (; !error && walk != end; walk.increment(error)) {
        const std::filesystem::directory_entry& entry = *walk;
        std::error_code ignored;  // an entry that cannot be looked at is no trial
        if (!entry.is_regular_file(ignored)) continue;
        files.push_back(entry.path().lexically_relative(base).generic_string());
    }
    if (error)
        throw Error(ErrorContext{base.string(), 0, "", -1},
                    "cannot list the files below this folder: " + error.message() +
                        "; check its permissions");
    std::sort(files.begin(), files.end());
    return files;
}

// The field values (field name -> value) of `relative`, a path below the
// base of `pattern`, when it matches the pattern and every field that appears
// twice has one value; nullopt otherwise.
std::optional<std::map<std::string, std::string>> matchFields(const PathPattern& pattern,
                                                              std::string::const_iterator begin,
                                                              std::string::const_iterator end) {
    std::smatch m;
    if (!std::regex_match(begin, end, m, *pattern.regex)) return std::nullopt;
    std::map<std::string, std::string> values;
    for (size_t k = 0; k < pattern.fields.size(); ++k) {
        const auto [it, fresh] = values.emplace(pattern.fields[k], m[k + 1].str());
        if (!fresh && it->second != m[k + 1].str()) return std::nullopt;
    }
    return values;
}

// Files below a folder, out of a sorted listing of relative paths: those of
// [begin, end), each without its first `skip` characters (the folder's own
// path within the listing).
struct Listing {
    std::vector<std::string>::const_iterator begin, end;
    size_t skip = 0;
};

Listing makeListing(const std::vector<std::string>& files) {
    return {files.begin(), files.end(), 0};
}

// Every file of `files` that matches `pattern` (whose base they are below),
// with its field values, sorted by path.
std::vector<std::pair<std::string, std::map<std::string, std::string>>> matchPattern(
    const PathPattern& pattern, const Listing& files) {
    std::vector<std::pair<std::string, std::map<std::string, std::string>>> found;
    for (auto it = files.begin; it != files.end; ++it)
        if (auto values =
                matchFields(pattern, it->begin() + static_cast<long>(files.skip), it->end()))
            found.emplace_back((pattern.base / it->substr(files.skip)).string(),
                               std::move(*values));
    std::sort(found.begin(), found.end());
    return found;
}

// The files below `base` out of `listed`, the files below `listedBase`, when
// `base` is `listedBase` or a folder below it that the walk of `listedBase`
// went into (no symbolic link on the way: the walk does not follow those,
// a walk from `base` itself would); nullopt otherwise. A subject's trial
// folder is most often one the static pattern's walk went through; walking
// it again for each subject cost a 100-subject batch 1,262 system calls.
std::optional<Listing> findFilesBelow(const std::filesystem::path& base,
                                      const std::filesystem::path& listedBase,
                                      const std::vector<std::string>& listed) {
    const std::filesystem::path inside = base.lexically_relative(listedBase);
    const std::string prefix = inside.generic_string();
    if (inside.empty() || prefix == ".." || prefix.rfind("../", 0) == 0) return std::nullopt;
    if (prefix == ".") return makeListing(listed);
    std::filesystem::path step = listedBase;
    for (const std::filesystem::path& part : inside) {
        // An empty part is a separator at the end ("trials//{trial}"): the
        // prefix below would then match nothing, so the folder is walked.
        step /= part;
        std::error_code error;
        if (part.empty() || part == "." || part == ".." ||
            std::filesystem::is_symlink(step, error) || error)
            return std::nullopt;
    }
    const std::string folder = prefix + "/";
    Listing files{std::lower_bound(listed.begin(), listed.end(), folder), listed.end(),
                  folder.size()};
    files.end = std::find_if(files.begin, listed.end(), [&](const std::string& path) {
        return path.compare(0, folder.size(), folder) != 0;
    });
    return files;
}

// The trial pattern of subject `id`: its {subject} fields filled in.
std::string makeSubjectTrialPattern(std::string trialPattern, const std::string& id) {
    // Search on after each id put in: an id that itself holds "{subject}"
    // would otherwise be replaced again, forever (found by fuzz_setup_xml).
    for (size_t pos = 0; (pos = trialPattern.find("{subject}", pos)) != std::string::npos;
         pos += id.size())
        trialPattern.replace(pos, 9, id);
    return trialPattern;
}

// The name of a trial file found by a trial pattern: its {trial} field, or
// the file stem when the pattern has none.
std::string makeTrialName(const std::string& path,
                          const std::map<std::string, std::string>& values) {
    const auto name = values.find("trial");
    return name != values.end() ? name->second : std::filesystem::path(path).stem().string();
}

}  // namespace

std::optional<std::string> findPatternTrialName(const std::string& trialPattern,
                                                const std::string& subjectId,
                                                const std::string& path,
                                                const ErrorContext& where) {
    const PathPattern pattern =
        makePathPattern(makeSubjectTrialPattern(trialPattern, subjectId), where);
    // A path relative() cannot resolve (a name too long for the file system,
    // say) is no match of the pattern; the file's own error comes when it is read.
    std::error_code failed;
    const std::string relative =
        std::filesystem::relative(std::filesystem::path(path), pattern.base, failed)
            .generic_string();
    if (failed || relative.empty()) return std::nullopt;
    const auto values = matchFields(pattern, relative.begin(), relative.end());
    if (!values) return std::nullopt;
    return makeTrialName(path, *values);
}

std::vector<SubjectSpec> discoverPatternSubjects(const std::string& staticPattern,
                                                 const std::string& trialPattern,
                                                 const Element& at) {
    const PathPattern statics = makePathPattern(staticPattern, at.at("static"));
    // The static pattern names the subjects: a {trial} field alone gives no
    // id (found by fuzz_setup_xml: std::map::at threw out of the reader).
    if (std::find(statics.fields.begin(), statics.fields.end(), "subject") == statics.fields.end())
        throw Error(at.at("static"), "pattern '" + staticPattern +
                                         "' has no {subject} field: it names each subject");
    std::vector<SubjectSpec> subjects;
    CompiledPatterns compiled;
    const std::vector<std::string> listed = listFilesBelow(statics.base);
    for (const auto& [file, values] : matchPattern(statics, makeListing(listed))) {
        SubjectSpec s;
        s.id = values.at("subject");
        s.staticPath = file;
        s.where = {at.getFile(), at.getLine()};
        const std::string trials = makeSubjectTrialPattern(trialPattern, s.id);
        const PathPattern trialFiles = makePathPattern(trials, at.at("trials"), &compiled);
        std::vector<std::string> walked;  // a folder the statics' walk did not go into
        std::optional<Listing> below = findFilesBelow(trialFiles.base, statics.base, listed);
        if (!below) {
            walked = listFilesBelow(trialFiles.base);
            below = makeListing(walked);
        }
        for (const auto& [trialFile, trialValues] : matchPattern(trialFiles, *below)) {
            if (trialFile == file) continue;  // the static trial may match the trial pattern too
            s.trials.push_back({trialFile, makeTrialName(trialFile, trialValues), s.where});
        }
        if (s.trials.empty())
            throw Error(at.at("trials"), "subject '" + s.id + "' (" + file +
                                             ") has no trial matching '" + trials + "'");
        subjects.push_back(std::move(s));
    }
    return subjects;
}

}  // namespace jointkin
