// Setup documents: the built-in setup types and reading them into a Setup.
#include "jointkin/setup.h"

#include <filesystem>
#include <map>
#include <set>

#include "builtin_types.h"
#include "jointkin/document.h"
#include "jointkin/error.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_checks.h"

namespace jointkin {
namespace {

PropertyInfo makeProperty(const std::string& name, ValueKind kind, bool required,
                          const std::string& def, const std::string& doc,
                          std::vector<std::string> choices = {}, double lo = -1e300,
                          double hi = 1e300, const std::string& unit = "") {
    return {name, kind, unit, required, def, std::move(choices), lo, hi, doc};
}

MarkerMap buildMarkerMap(const Element* map, ErrorCollector& errors) {
    MarkerMap result;
    if (!map) return result;
    std::set<std::string> from;
    for (const Element* m : map->findChildren("Map")) {
        if (!from.insert(m->getText("from")).second)
            errors.add(m->at("from"), "label '" + m->getText("from") + "' is mapped twice");
        result.emplace_back(m->getText("from"), m->getText("to"));
    }
    return result;
}

}  // namespace

void registerSetupTypes(Registry& r) {
    r.add(makeTypeInfo(
        "JointkinSetup", "Document",
        "A run: the model, how to read the trials, the output file and the subjects. Relative "
        "paths "
        "resolve against this file's folder.",
        {makeProperty("format_version", ValueKind::Integer, false, "1", "setup format version (1)",
                      {}, 1, 1)},
        {{"JointkinModel", 1, 1, "the model, inline or as <JointkinModel file=\"model.xml\"/>"},
         {"Input", 0, 1, "units, lab axes and processing of the trial files"},
         {"MarkerMap", 0, 1, "file labels to model marker names"},
         {"Output", 1, 1, "the HDF5 file"},
         {"Subject", 1, -1, "a subject with its static and dynamic trials"}}));
    r.add(makeTypeInfo(
        "Input", "Setup", "How trial files are read.",
        {makeProperty("units", ValueKind::Choice, false, "",
                      "unit of files that declare none (a file declaring another unit is an error)",
                      {"mm", "cm", "m"}),
         makeProperty("lab_axes", ValueKind::Text, false, "z-up",
                      "lab rotation at import: z-up, y-up (X forward, Y up, Z right) or new X,Y,Z "
                      "as old axes, e.g. \"x,-z,y\"")},
        {{"GapFill", 0, 1, "fill short gaps"},
         {"LowPass", 0, 1, "zero-lag Butterworth low-pass"}}));
    r.add(makeTypeInfo(
        "GapFill", "Processing",
        "Fills interior gaps of at most max_frames by a cubic spline; longer gaps stay NaN.",
        {makeProperty("max_frames", ValueKind::Integer, true, "", "longest gap filled, in frames",
                      {}, 1, 1e9)}));
    r.add(makeTypeInfo(
        "LowPass", "Processing",
        "Zero-lag Butterworth low-pass (forward and backward), each run of valid samples alone.",
        {makeProperty("cutoff_hz", ValueKind::Number, true, "",
                      "cutoff of one pass (as MATLAB butter + filtfilt)", {}, 1e-6, 1e9, "Hz"),
         makeProperty("order", ValueKind::Integer, false, "4", "filter order of one pass", {}, 1,
                      8)}));
    r.add(makeTypeInfo("MarkerMap", "Setup", "Renames file labels to the model's marker names.", {},
                       {{"Map", 0, -1, "one label"}}));
    r.add(
        makeTypeInfo("Map", "Setup", "One renamed label.",
                     {makeProperty("from", ValueKind::Label, true, "", "label in the trial files"),
                      makeProperty("to", ValueKind::Label, true, "", "marker name in the model")}));
    r.add(makeTypeInfo("Output", "Setup", "The HDF5 result file (layout: docs/hdf5-layout.md).",
                       {makeProperty("path", ValueKind::Path, true, "", "output file"),
                        makeProperty("angle_units", ValueKind::Choice, false, "deg",
                                     "unit of the angle datasets", {"deg", "rad"}),
                        makeProperty("poses", ValueKind::Choice, false, "true",
                                     "write per-frame segment poses", {"true", "false"})}));
    r.add(makeTypeInfo("Subject", "Setup",
                       "One subject: a static trial and one or more dynamic trials.",
                       {makeProperty("id", ValueKind::Name, true, "", "subject name (HDF5 group)")},
                       {{"Static", 1, 1, "the static calibration trial"},
                        {"Trial", 1, -1, "a dynamic trial"},
                        {"MarkerMap", 0, 1, "extra label renames for this subject"}}));
    r.add(makeTypeInfo(
        "Static", "Setup", "The static calibration trial (several frames are averaged).",
        {makeProperty("path", ValueKind::Path, true, "", "trial file (.c3d, .trc, .csv, .mat)")}));
    r.add(makeTypeInfo(
        "Trial", "Setup", "A dynamic trial.",
        {makeProperty("path", ValueKind::Path, true, "", "trial file (.c3d, .trc, .csv, .mat)"),
         makeProperty("name", ValueKind::Name, false, "",
                      "output group name (default: the file stem)")}));
}

void applyMarkerMap(MarkerTrial& trial, const MarkerMap& map) {
    if (map.empty()) return;
    std::map<std::string, std::string> rename(map.begin(), map.end());
    for (std::string& label : trial.labels)
        if (const auto it = rename.find(label); it != rename.end()) label = it->second;
    std::set<std::string> seen;
    for (const std::string& label : trial.labels)
        if (!seen.insert(label).second)
            throw Error(ErrorContext{trial.sourceFile, 0, label, -1},
                        "after the marker map two markers of the trial are named '" + label + "'");
}

Setup readSetupFile(const std::string& path) {
    Setup setup;
    setup.sourceFile = path;
    setup.sourceText = readDocumentSource(path);
    ErrorCollector errors;
    const Element root = readDocumentText(setup.sourceText, path, "JointkinSetup", errors);
    if (root.getType() != "JointkinSetup") {
        errors.throwIfAny();
        return setup;
    }
    if (const Element* model = root.findChild("JointkinModel")) {
        setup.modelFile = model->getFile();
        const std::string text =
            model->getFile() == path ? setup.sourceText : readDocumentSource(model->getFile());
        buildModel(*model, text, setup.model, errors);
    }
    if (const Element* input = root.findChild("Input")) {
        if (input->isGiven("units")) setup.inputUnit = parseLengthUnit(input->getText("units"));
        setup.labAxes = input->getText("lab_axes");
        if (const std::optional<SimTK::Rotation> R = parseLabAxes(setup.labAxes))
            setup.R_LabFile = *R;
        else
            errors.add(input->at("lab_axes"),
                       "'" + setup.labAxes +
                           "' is not z-up, y-up or three signed axes like \"x,-z,y\" "
                           "forming a rotation");
        if (const Element* g = input->findChild("GapFill"))
            setup.processing.gapFillMaxFrames = g->getInteger("max_frames");
        if (const Element* l = input->findChild("LowPass")) {
            setup.processing.lowpassCutoff_hz = l->getNumber("cutoff_hz");
            setup.processing.lowpassOrder = static_cast<int>(l->getInteger("order"));
        }
    }
    setup.markerMap = buildMarkerMap(root.findChild("MarkerMap"), errors);
    if (const Element* output = root.findChild("Output")) {
        setup.outputPath = output->getPath("path");
        setup.angleUnit =
            output->getText("angle_units") == "rad" ? AngleUnit::Radian : AngleUnit::Degree;
        setup.writePoses = output->getText("poses") == "true";
    }
    std::set<std::string> ids;
    for (const Element* s : root.findChildren("Subject")) {
        SubjectSpec subject;
        subject.id = s->getText("id");
        subject.where = {s->getFile(), s->getLine()};
        if (!ids.insert(subject.id).second)
            errors.add(s->at("id"), "subject '" + subject.id + "' is listed twice");
        if (const Element* st = s->findChild("Static")) subject.staticPath = st->getPath("path");
        std::set<std::string> names;
        for (const Element* t : s->findChildren("Trial")) {
            TrialSpec trial;
            trial.path = t->getPath("path");
            trial.name = t->isGiven("name") ? t->getText("name")
                                            : std::filesystem::path(trial.path).stem().string();
            trial.where = {t->getFile(), t->getLine()};
            if (!names.insert(trial.name).second)
                errors.add(t->at("path"), "subject '" + subject.id + "' has two trials named '" +
                                              trial.name + "' (give one a name=)");
            subject.trials.push_back(trial);
        }
        subject.markerMap = buildMarkerMap(s->findChild("MarkerMap"), errors);
        setup.subjects.push_back(std::move(subject));
    }
    errors.throwIfAny();
    return setup;
}

}  // namespace jointkin
