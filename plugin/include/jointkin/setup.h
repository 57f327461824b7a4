// The setup document (OpenSim's "tool" file): model, inputs, marker names,
// lab axes, processing, output, subjects and their trials. Relative paths
// resolve against the setup file's folder; any element written as
// <Element file="other.xml"/> is read from that file (document.h).
#pragma once

#include <SimTKcommon.h>

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "jointkin/checksum.h"
#include "jointkin/marker_trial.h"
#include "jointkin/model.h"
#include "jointkin/trial_import.h"
#include "jointkin/units.h"

namespace jointkin {

struct TrialSpec {
    std::string path;  ///< resolved path of the trial file
    std::string name;  ///< group name in the output (default: the file stem)
    SourceLocation where;
};

/// A model read for some subjects, with the file its text came from.
struct SetupModel {
    Model model;
    std::string file;
};

struct SubjectSpec {
    std::string id;
    std::string staticPath;
    std::vector<TrialSpec> trials;
    MarkerMap markerMap;  ///< applied after the setup's map (mergeMarkerMaps)
    /// <Parameter name= value=>: subject parameters by "GROUP:NAME" (e.g.
    /// "PROCESSING:RLegLength"), in the units the file would hold them in.
    /// Each replaces the static trial's parameter of that name (case
    /// ignored), or adds it when the file has none (setStaticParameters).
    std::vector<std::pair<std::string, double>> parameters;
    /// The leg (or side) measured; it picks the setup's <SideModel> of that
    /// side. Side::None: the subject takes the setup's model.
    Side side = Side::None;
    /// This subject's model: its own <JointkinModel>, or the <SideModel> of
    /// its side; null for the setup's model. Use Setup::modelFor().
    std::shared_ptr<const SetupModel> model;
    SourceLocation where;
};

struct Setup {
    std::string sourceFile;  ///< the setup file ("" for a command-line run)
    std::string sourceText;
    /// Every file its text includes (file=), models included: none of them
    /// may be the output.
    std::vector<std::string> includedFiles;
    Model model;
    std::string modelFile;                ///< where the model text came from
    std::optional<LengthUnit> inputUnit;  ///< for files that declare none
    /// <Input rate_hz>: the rate of files that declare none (TrialReadOptions::rate_hz).
    std::optional<double> inputRate_hz;
    ErrorContext inputRateWhere;
    std::string labAxes = "z-up";  ///< lab-axes spec, see parseLabAxes()
    SimTK::Rotation R_LabFile;     ///< applied to every trial at import
    MarkerMap markerMap;
    ProcessingSpec processing;  ///< of the dynamic trials (the static one is averaged)
    std::string outputPath;
    AngleUnit angleUnit = AngleUnit::Degree;
    bool writePoses = false;               ///< <Output poses="true">: per-frame segment poses
    Checksum checksum = kDefaultChecksum;  ///< <Output checksums=...>: input digests
    int outputGzip = 0;                    ///< <Output compression="gzip">: its gzip_level; 0 none
    std::vector<SubjectSpec> subjects;

    /// The model `subject` is computed with, and the file its text came from.
    const Model& modelFor(const SubjectSpec& subject) const {
        return subject.model ? subject.model->model : model;
    }
    const std::string& modelFileFor(const SubjectSpec& subject) const {
        return subject.model ? subject.model->file : modelFile;
    }
};

/// Reads and checks a setup document; one Error lists every problem.
Setup readSetupFile(const std::string& path);

/// Puts a subject's <Parameter>s into its static trial's parameters, each
/// replacing a parameter of the same name (case ignored) the file holds.
void setStaticParameters(const SubjectSpec& subject, MarkerTrial& staticTrial);

}  // namespace jointkin
