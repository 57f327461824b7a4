// jointkin merge: shard files (or any result files of one model) into one.
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "jointkin/error.h"
#include "jointkin/result_file.h"
#include "jointkin/setup.h"

namespace jointkin::cli {
namespace {

struct MergeOptions {
    std::string out;
    std::string setupFile;
    std::vector<std::string> inputs;
};

// The subjects of the inputs, in input order.
std::vector<SubjectSource> listInputSubjects(const std::vector<std::string>& inputs) {
    std::vector<SubjectSource> subjects;
    for (const std::string& file : inputs) {
        const ResultFileInfo info = readResultFileInfo(file);
        if (!info.interrupted.empty())
            std::fprintf(stderr,
                         "jointkin: warning: %s is the file of a run stopped by %s: it lacks the "
                         "subjects that run did not finish, and so does the merged file (rerun "
                         "that run to complete it)\n",
                         file.c_str(), info.interrupted.c_str());
        for (const ResultFileInfo::Subject& s : info.subjects) subjects.push_back({s.id, file, ""});
    }
    return subjects;
}

// The subjects of the setup, in its order, each from the input that holds it
// or, where none does, missing. A subject of the inputs that the setup does not
// list is an Error: the inputs came from another setup.
std::vector<SubjectSource> listSetupSubjects(const std::string& setupFile,
                                             const std::vector<SubjectSource>& found) {
    const Setup setup = readSetupFile(setupFile);
    std::map<std::string, const SubjectSource*> byId;
    for (const SubjectSource& s : found) byId.emplace(s.id, &s);
    std::vector<SubjectSource> subjects;
    for (const SubjectSpec& spec : setup.subjects) {
        const auto it = byId.find(spec.id);
        if (it == byId.end()) {
            subjects.push_back({spec.id, "",
                                "in none of the merged files (" + setupFile +
                                    " lists it; did its shard finish?)"});
            continue;
        }
        subjects.push_back(*it->second);
        byId.erase(it);
    }
    for (const SubjectSource& s : found)
        if (byId.count(s.id))
            throw Error(ErrorContext{s.file, 0, "subject '" + s.id + "'", -1},
                        "not a subject of " + setupFile);
    return subjects;
}

int merge(const MergeOptions& o, const std::string& commandLine) {
    std::vector<SubjectSource> subjects = listInputSubjects(o.inputs);
    if (!o.setupFile.empty()) {
        std::error_code ignored;  // a new output is no input
        if (std::filesystem::equivalent(o.setupFile, o.out, ignored))
            throw Error(ErrorContext{o.out, 0, "", -1},
                        "the merged file is the same file as the setup '" + o.setupFile +
                            "'; nothing was written: choose another --out");
        subjects = listSetupSubjects(o.setupFile, subjects);
    }
    mergeResultFiles(subjects, o.out, commandLine);
    int missing = 0;
    for (const SubjectSource& s : subjects) {
        if (!s.file.empty()) continue;
        std::fprintf(stderr, "jointkin: subject %s is missing: %s\n", s.id.c_str(),
                     s.missing.c_str());
        ++missing;
    }
    std::printf("merged %zu subjects from %zu files into %s", subjects.size() - missing,
                o.inputs.size(), o.out.c_str());
    if (missing > 0) std::printf("; %d subjects of the setup missing, written as failed", missing);
    std::printf("\n");
    return missing > 0 ? kExitPartial : kExitOk;
}

}  // namespace

Command addMergeCommand(CLI::App& app, const std::string& commandLine) {
    CLI::App* command =
        addCommand(app, "merge", "combine result files (shards) of one model",
                   "jointkin merge -o OUT.h5 [--setup SETUP.xml] IN.h5 [IN.h5 ...]",
                   "Combines result files made with the same model (e.g. the shards of a\n"
                   "run --shard K/N) into one file of the same layout. Subjects keep the order\n"
                   "of the inputs; a subject in two inputs is an error. With --setup, the\n"
                   "merged file has the setup's subjects in its order: one that no input holds\n"
                   "(a shard that crashed) is written as failed and named, and the exit\n"
                   "status is 3.\n");
    const auto o = std::make_shared<MergeOptions>();
    command->add_option("IN.h5", o->inputs, "result files to merge")->required();
    command->add_option("-o,--out", o->out, "the merged file to write")
        ->type_name("OUT.h5")
        ->required();
    command
        ->add_option("--setup", o->setupFile,
                     "the setup the inputs were run from: its subjects\nmissing from every "
                     "input are written as failed")
        ->type_name("SETUP.xml");
    return {command, [o, commandLine] { return merge(*o, commandLine); }};
}

}  // namespace jointkin::cli
