// Setup documents: the built-in setup types and reading them into a Setup.
#include "jointkin/setup.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <set>

#include "documents/builtin_types.h"
#include "jointkin/document.h"
#include "jointkin/error.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_import.h"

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

// The parts of `pattern` (an absolute or setup-relative path with {subject}
// and {trial} fields) as a regex over paths below `base`, the folder before
// the first field.
struct PathPattern {
    std::filesystem::path base;
    std::regex regex;
    std::vector<std::string> fields;  // in order of the capture groups
};

PathPattern makePathPattern(const std::string& pattern, const ErrorContext& where) {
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
    p.regex = std::regex(expression);
    return p;
}

// Matches of `pattern` below its base folder: field name -> value, per file.
std::vector<std::pair<std::string, std::map<std::string, std::string>>> findPatternFiles(
    const PathPattern& pattern) {
    std::vector<std::pair<std::string, std::map<std::string, std::string>>> files;
    if (!std::filesystem::is_directory(pattern.base)) return files;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(pattern.base)) {
        if (!entry.is_regular_file()) continue;
        const std::string relative =
            std::filesystem::relative(entry.path(), pattern.base).generic_string();
        std::smatch m;
        if (!std::regex_match(relative, m, pattern.regex)) continue;
        std::map<std::string, std::string> values;
        bool consistent = true;
        for (size_t k = 0; k < pattern.fields.size(); ++k) {
            const auto [it, fresh] = values.emplace(pattern.fields[k], m[k + 1].str());
            consistent = consistent && (fresh || it->second == m[k + 1].str());
        }
        if (consistent) files.emplace_back(entry.path().string(), values);
    }
    std::sort(files.begin(), files.end());
    return files;
}

std::vector<SubjectSpec> findPatternSubjects(const std::string& staticPattern,
                                             const std::string& trialPattern, const Element& at) {
    const PathPattern statics = makePathPattern(staticPattern, at.at("static"));
    std::vector<SubjectSpec> subjects;
    for (const auto& [file, values] : findPatternFiles(statics)) {
        SubjectSpec s;
        s.id = values.at("subject");
        s.staticPath = file;
        s.where = {at.getFile(), at.getLine()};
        std::string trials = trialPattern;
        for (size_t pos; (pos = trials.find("{subject}")) != std::string::npos;)
            trials.replace(pos, 9, s.id);
        for (const auto& [trialFile, trialValues] :
             findPatternFiles(makePathPattern(trials, at.at("trials")))) {
            if (trialFile == file) continue;  // the static trial may match the trial pattern too
            const auto name = trialValues.find("trial");
            s.trials.push_back({trialFile,
                                name != trialValues.end()
                                    ? name->second
                                    : std::filesystem::path(trialFile).stem().string(),
                                s.where});
        }
        if (s.trials.empty())
            throw Error(at.at("trials"), "subject '" + s.id + "' (" + file +
                                             ") has no trial matching '" + trials + "'");
        subjects.push_back(std::move(s));
    }
    return subjects;
}

Side parseSide(const std::string& text) {
    return text == "right" ? Side::Right : text == "left" ? Side::Left : Side::None;
}

// The model of a <JointkinModel> element (inline in the setup, or included).
std::shared_ptr<SetupModel> readModelElement(const Element& element, const Setup& setup,
                                             ErrorCollector& errors) {
    auto result = std::make_shared<SetupModel>();
    result->file = element.getFile();
    const std::string text = element.getFile() == setup.sourceFile
                                 ? setup.sourceText
                                 : readDocumentSource(element.getFile());
    buildModel(element, text, result->model, errors);
    return result;
}

// A subject of one side cannot take a model with a joint of the other side.
void checkModelSide(const SubjectSpec& subject, const Model& model, const std::string& modelFile,
                    const ErrorContext& at, ErrorCollector& errors) {
    if (subject.side == Side::None) return;
    for (const JointDef& joint : model.joints)
        if (joint.side != Side::None && joint.side != subject.side) {
            errors.add(at, "subject '" + subject.id + "' is side=\"" + toString(subject.side) +
                               "\" but its model (" + modelFile + ") has the " +
                               toString(joint.side) + " joint '" + joint.name +
                               "'; give the setup a <SideModel side=\"" + toString(subject.side) +
                               "\"> or the subject its own model");
            return;
        }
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
         {"SideModel", 0, 2, "the model for the subjects of one side"},
         {"Subject", 0, -1, "a subject with its static and dynamic trials"},
         {"SubjectPattern", 0, -1, "subjects found by path patterns"}}));
    r.add(makeTypeInfo(
        "SubjectPattern", "Setup",
        "Finds subjects on disk: {subject} and {trial} each stand for one part of a file or folder "
        "name. Every match of `static` is a subject; its trials are the matches of `trials` with "
        "that subject. An explicit <Subject> of the same id replaces the found one.",
        {makeProperty("static", ValueKind::Path, true, "", "e.g. data/{subject}/static.c3d"),
         makeProperty("trials", ValueKind::Path, true, "",
                      "e.g. data/{subject}/{trial}.c3d; {trial} names the trial"),
         makeProperty("side", ValueKind::Choice, false, "",
                      "side of the subjects found; picks the <SideModel> of that side",
                      {"right", "left"})},
        {{"MarkerMap", 0, 1, "label renames for the subjects found"}}));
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
    r.add(makeTypeInfo(
        "Subject", "Setup", "One subject: a static trial and one or more dynamic trials.",
        {makeProperty("id", ValueKind::Name, true, "", "subject name (HDF5 group)"),
         makeProperty("side", ValueKind::Choice, false, "",
                      "side measured; picks the <SideModel> of that side", {"right", "left"})},
        {{"JointkinModel", 0, 1, "this subject's own model (overrides the setup's)"},
         {"Static", 1, 1, "the static calibration trial"},
         {"Trial", 1, -1, "a dynamic trial"},
         {"MarkerMap", 0, 1, "extra label renames for this subject"}}));
    r.add(makeTypeInfo(
        "SideModel", "Setup",
        "The model for subjects with this side=, e.g. knee_left.xml beside a right-knee setup "
        "model. Subjects without a side take the setup's model.",
        {makeProperty("side", ValueKind::Choice, true, "", "the subjects' side",
                      {"right", "left"})},
        {{"JointkinModel", 1, 1, "the model, inline or as <JointkinModel file=\"model.xml\"/>"}}));
    r.add(makeTypeInfo(
        "Static", "Setup", "The static calibration trial (several frames are averaged).",
        {makeProperty("path", ValueKind::Path, true, "", "trial file (.c3d, .trc, .csv, .mat)")}));
    r.add(makeTypeInfo(
        "Trial", "Setup", "A dynamic trial.",
        {makeProperty("path", ValueKind::Path, true, "", "trial file (.c3d, .trc, .csv, .mat)"),
         makeProperty("name", ValueKind::Name, false, "",
                      "output group name (default: the file stem)")}));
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
        std::shared_ptr<SetupModel> m = readModelElement(*model, setup, errors);
        setup.model = std::move(m->model);
        setup.modelFile = m->file;
    }
    std::map<Side, std::shared_ptr<const SetupModel>> sideModels;
    for (const Element* e : root.findChildren("SideModel")) {
        const Side side = parseSide(e->getText("side"));
        if (sideModels.count(side))
            errors.add(e->at("side"),
                       std::string("a second <SideModel> for side ") + toString(side));
        else if (const Element* model = e->findChild("JointkinModel"))
            sideModels[side] = readModelElement(*model, setup, errors);
    }
    auto chooseModel = [&](SubjectSpec& subject, const Element& at) {
        const ErrorContext where = at.isGiven("side") ? at.at("side") : at.at();
        if (const Element* own = at.findChild("JointkinModel"))
            subject.model = readModelElement(*own, setup, errors);
        else if (const auto it = sideModels.find(subject.side); it != sideModels.end())
            subject.model = it->second;
        checkModelSide(subject, setup.modelFor(subject), setup.modelFileFor(subject), where,
                       errors);
    };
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
    std::vector<SubjectSpec> found;
    for (const Element* p : root.findChildren("SubjectPattern")) {
        try {
            for (SubjectSpec& s :
                 findPatternSubjects(p->getPath("static"), p->getPath("trials"), *p)) {
                s.markerMap = buildMarkerMap(p->findChild("MarkerMap"), errors);
                s.side = parseSide(p->getText("side"));
                chooseModel(s, *p);
                found.push_back(std::move(s));
            }
        } catch (const Error& e) {
            errors.add(e.where(), e.detail());
        }
    }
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
        subject.side = parseSide(s->getText("side"));
        chooseModel(subject, *s);
        setup.subjects.push_back(std::move(subject));
    }
    for (SubjectSpec& s : found)
        if (ids.insert(s.id).second) setup.subjects.push_back(std::move(s));
    if (setup.subjects.empty())
        errors.add(
            root.at(),
            "the setup has no subjects (no <Subject>, and no <SubjectPattern> matched a file)");
    errors.throwIfAny();
    return setup;
}

}  // namespace jointkin
