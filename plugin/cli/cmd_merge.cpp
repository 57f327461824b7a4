// jointkin merge: shard files (or any result files of one model) into one.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "jointkin/result_file.h"

namespace jointkin::cli {
namespace {

struct MergeOptions {
    std::string out;
    std::vector<std::string> inputs;
};

int merge(const MergeOptions& o, const std::string& commandLine) {
    std::vector<SubjectSource> subjects;
    for (const std::string& file : o.inputs) {
        const ResultFileInfo info = readResultFileInfo(file);
        if (!info.interrupted.empty())
            std::fprintf(stderr,
                         "jointkin: warning: %s is the file of a run stopped by %s: it lacks the "
                         "subjects that run did not finish, and so does the merged file (rerun "
                         "that run to complete it)\n",
                         file.c_str(), info.interrupted.c_str());
        for (const ResultFileInfo::Subject& s : info.subjects) subjects.push_back({s.id, file});
    }
    mergeResultFiles(subjects, o.out, commandLine);
    std::printf("merged %zu subjects from %zu files into %s\n", subjects.size(), o.inputs.size(),
                o.out.c_str());
    return kExitOk;
}

}  // namespace

Command addMergeCommand(CLI::App& app, const std::string& commandLine) {
    CLI::App* command =
        addCommand(app, "merge", "combine result files (shards) of one model",
                   "jointkin merge -o OUT.h5 IN.h5 [IN.h5 ...]",
                   "Combines result files made with the same model (e.g. the shards of a\n"
                   "run --shard K/N) into one file of the same layout. Subjects keep the order\n"
                   "of the inputs; a subject in two inputs is an error.\n");
    const auto o = std::make_shared<MergeOptions>();
    command->add_option("IN.h5", o->inputs, "result files to merge")->required();
    command->add_option("-o,--out", o->out, "the merged file to write")
        ->type_name("OUT.h5")
        ->required();
    return {command, [o, commandLine] { return merge(*o, commandLine); }};
}

}  // namespace jointkin::cli
