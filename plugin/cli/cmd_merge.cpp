// jointkin merge: shard files (or any result files of one model) into one.
#include <cstdio>

#include "commands.h"
#include "jointkin/error.h"
#include "jointkin/result_file.h"

namespace jointkin::cli {

int runMerge(const std::vector<std::string>& args, const std::string& commandLine) {
    std::string out;
    std::vector<std::string> inputs;
    for (size_t i = 0; i < args.size(); ++i) {
        if (args[i] == "--help" || args[i] == "-h") {
            std::printf(
                "usage: jointkin merge -o OUT.h5 IN.h5 [IN.h5 ...]\n"
                "Combines result files made with the same model (e.g. the shards of a\n"
                "run --shard K/N) into one file of the same layout. Subjects keep the order\n"
                "of the inputs; a subject in two inputs is an error.\n");
            return kExitOk;
        }
        if (args[i] == "-o" || args[i] == "--out") {
            if (i + 1 >= args.size()) break;
            out = args[++i];
        } else {
            inputs.push_back(args[i]);
        }
    }
    if (out.empty() || inputs.empty()) {
        std::fprintf(stderr,
                     "jointkin merge: needs -o OUT.h5 and at least one input (see --help)\n");
        return kExitUsage;
    }
    try {
        std::vector<SubjectSource> subjects;
        for (const std::string& file : inputs)
            for (const ResultFileInfo::Subject& s : readResultFileInfo(file).subjects)
                subjects.push_back({s.id, file});
        mergeResultFiles(subjects, out, commandLine);
        std::printf("merged %zu subjects from %zu files into %s\n", subjects.size(), inputs.size(),
                    out.c_str());
        return kExitOk;
    } catch (const Error& e) {
        std::fprintf(stderr, "jointkin: error: %s\n", e.what());
        return kExitFailed;
    }
}

}  // namespace jointkin::cli
