// What `jointkin run` prints about the subjects it computed.
#pragma once

#include <string>

#include "jointkin/model.h"
#include "jointkin/result_file.h"
#include "jointkin/run.h"
#include "jointkin/units.h"

namespace jointkin::cli {

/// Per joint the static angles, per trial the valid frames and per angle its
/// minimum and peak (with its time), in `angleUnit`.
void printSummary(const Model& model, const SubjectResult& subject, AngleUnit angleUnit);

/// The end of a run: each failed subject with its error (always), the
/// subjects resumed and the file written (unless `quiet`). Returns the exit
/// code: kExitFailed if no subject succeeded, kExitPartial if some failed.
int reportRun(const RunReport& report, const std::string& outputPath, bool quiet);

}  // namespace jointkin::cli
