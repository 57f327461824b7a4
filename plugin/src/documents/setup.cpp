// Reading setup documents into a Setup (setup.h). The setup's types are in
// setup_types.cpp, finding subjects by path patterns in subject_patterns.cpp.
#include "jointkin/setup.h"

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <map>
#include <set>

#include "documents/subject_patterns.h"
#include "jointkin/document.h"
#include "jointkin/error.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_import.h"
#include "support/text.h"

namespace jointkin {
namespace {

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
    setup.includedFiles = listIncludedFiles(root);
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
        if (input->isGiven("rate_hz")) {
            setup.inputRate_hz = input->getNumber("rate_hz");
            setup.inputRateWhere = input->at("rate_hz");
        }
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
        setup.checksum = parseChecksum(output->getText("checksums")).value_or(Checksum::Xxh3);
        if (output->getText("compression") == "gzip")
            setup.outputGzip = static_cast<int>(output->getInteger("gzip_level"));
    }
    std::set<std::string> ids;
    std::vector<SubjectSpec> found;
    for (const Element* p : root.findChildren("SubjectPattern")) {
        try {
            for (SubjectSpec& s :
                 discoverPatternSubjects(p->getPath("static"), p->getPath("trials"), *p)) {
                s.markerMap = buildMarkerMap(p->findChild("MarkerMap"), errors);
                s.side = parseSide(p->getText("side"));
                chooseModel(s, *p);
                found.push_back(std::move(s));
            }
        } catch (const Error& e) {
            errors.add(e.where(), e.detail());
        }
    }
    // A listed trial without name= that a pattern also finds gets the
    // pattern's name, so one file has one name however it is listed.
    const auto nameListedTrial = [&](const std::string& id, const std::string& trialPath) {
        for (const Element* p : root.findChildren("SubjectPattern")) {
            try {
                if (std::optional<std::string> name =
                        findPatternTrialName(p->getPath("trials"), id, trialPath, p->at("trials")))
                    return *name;
            } catch (const Error&) {
                // the pattern's own error is already collected above
            }
        }
        return std::filesystem::path(trialPath).stem().string();
    };
    for (const Element* s : root.findChildren("Subject")) {
        SubjectSpec subject;
        subject.id = s->getText("id");
        subject.where = {s->getFile(), s->getLine()};
        if (!ids.insert(subject.id).second)
            errors.add(s->at("id"), "subject '" + subject.id + "' is listed twice");
        if (const Element* st = s->findChild("Static")) subject.staticPath = st->getPath("path");
        std::map<std::string, std::string> names;  // trial name -> its path
        for (const Element* t : s->findChildren("Trial")) {
            TrialSpec trial;
            trial.path = t->getPath("path");
            trial.name =
                t->isGiven("name") ? t->getText("name") : nameListedTrial(subject.id, trial.path);
            trial.where = {t->getFile(), t->getLine()};
            const auto [first, isNew] = names.emplace(trial.name, trial.path);
            if (!isNew)
                errors.add(t->at("path"), "subject '" + subject.id + "' has two trials named '" +
                                              trial.name + "' (" + first->second +
                                              " and this one; give one a name=)");
            subject.trials.push_back(trial);
        }
        subject.markerMap = buildMarkerMap(s->findChild("MarkerMap"), errors);
        for (const Element* p : s->findChildren("Parameter")) {
            const std::string name = p->getText("name");
            for (const auto& [earlier, value] : subject.parameters)
                if (text::equalsIgnoringCase(earlier, name))
                    errors.add(p->at("name"),
                               "subject '" + subject.id + "' gives parameter '" + name + "' twice");
            subject.parameters.emplace_back(name, p->getNumber("value"));
        }
        subject.side = parseSide(s->getText("side"));
        chooseModel(subject, *s);
        if (subject.staticPath.empty()) {
            const std::string need = setup.modelFor(subject).findStaticTrialNeed();
            if (!need.empty())
                errors.add(s->at(),
                           "subject '" + subject.id +
                               "' has no <Static> trial, and its model needs one: " + need);
        }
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

void setStaticParameters(const SubjectSpec& subject, MarkerTrial& staticTrial) {
    for (const auto& [name, value] : subject.parameters) {
        for (auto it = staticTrial.parameters.begin(); it != staticTrial.parameters.end();)
            it = text::equalsIgnoringCase(it->first, name) ? staticTrial.parameters.erase(it)
                                                           : std::next(it);
        staticTrial.parameters[name] = {value};
    }
}

}  // namespace jointkin
