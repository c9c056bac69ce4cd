#include "dicom/dicom_catalog.h"

#include "core/error.h"
#include "dicom/dicom_file.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dcsequen.h>
#include <dcmtk/dcmdata/dcuid.h>

#include <algorithm>
#include <filesystem>
#include <map>

namespace isoink {
namespace {

DicomKind kind_of(const std::string& sop_class, const std::string& modality) {
    if (sop_class == UID_CTImageStorage) return DicomKind::ct;
    if (sop_class == UID_RTDoseStorage) return DicomKind::rt_dose;
    if (sop_class == UID_RTStructureSetStorage) return DicomKind::rt_structure_set;
    if (sop_class == UID_RTPlanStorage || sop_class == UID_RTIonPlanStorage)
        return DicomKind::rt_plan;
    // No (or another) SOP Class UID: the Modality decides.
    if (modality == "CT" && sop_class.empty()) return DicomKind::ct;
    if (modality == "RTDOSE") return DicomKind::rt_dose;
    if (modality == "RTSTRUCT") return DicomKind::rt_structure_set;
    if (modality == "RTPLAN") return DicomKind::rt_plan;
    return DicomKind::other;
}

// The items of a sequence (none when absent).
std::vector<DcmItem*> items(DcmItem& parent, const DcmTagKey& tag) {
    std::vector<DcmItem*> out;
    DcmSequenceOfItems* seq = nullptr;
    if (parent.findAndGetSequence(tag, seq).good() && seq)
        for (unsigned long i = 0; i < seq->card(); ++i) out.push_back(seq->getItem(i));
    return out;
}

std::string text(const DicomFile& f, DcmItem& item, const DcmTagKey& tag) {
    return f.text(item, tag).value_or("");
}

DicomObject describe(const DicomFile& f) {
    DcmItem& ds = f.dataset();
    DicomObject o;
    o.path = f.path();
    o.modality = f.modality();
    o.kind = kind_of(text(f, ds, DCM_SOPClassUID), o.modality);
    o.sop_instance = text(f, ds, DCM_SOPInstanceUID);
    o.series = text(f, ds, DCM_SeriesInstanceUID);
    o.frame_of_reference = text(f, ds, DCM_FrameOfReferenceUID);
    switch (o.kind) {
        case DicomKind::rt_dose:
            o.summation = text(f, ds, DCM_DoseSummationType);
            for (DcmItem* r : items(ds, DCM_ReferencedRTPlanSequence))
                o.references.push_back(text(f, *r, DCM_ReferencedSOPInstanceUID));
            break;
        case DicomKind::rt_plan:
            o.description = text(f, ds, DCM_RTPlanLabel);
            for (DcmItem* r : items(ds, DCM_ReferencedStructureSetSequence))
                o.references.push_back(text(f, *r, DCM_ReferencedSOPInstanceUID));
            break;
        case DicomKind::rt_structure_set:
            o.description = text(f, ds, DCM_StructureSetLabel);
            // The structure set's frame is in its Referenced Frame of Reference Sequence.
            for (DcmItem* fr : items(ds, DCM_ReferencedFrameOfReferenceSequence)) {
                if (o.frame_of_reference.empty())
                    o.frame_of_reference = text(f, *fr, DCM_FrameOfReferenceUID);
                for (DcmItem* st : items(*fr, DCM_RTReferencedStudySequence))
                    for (DcmItem* se : items(*st, DCM_RTReferencedSeriesSequence))
                        o.referenced_series.push_back(text(f, *se, DCM_SeriesInstanceUID));
            }
            break;
        default:
            o.description = text(f, ds, DCM_SeriesDescription);
            break;
    }
    return o;
}

std::string names(const std::vector<const DicomObject*>& list) {
    std::string out;
    for (const DicomObject* o : list)
        out += (out.empty() ? "" : ", ") + o->path +
               (o->description.empty() ? "" : " ('" + o->description + "')");
    return out;
}

const DicomObject* by_instance(const std::vector<const DicomObject*>& list,
                               const std::vector<std::string>& uids) {
    for (const std::string& uid : uids)
        for (const DicomObject* o : list)
            if (!uid.empty() && o->sop_instance == uid) return o;
    return nullptr;
}

}  // namespace

DicomObject describe_dicom_file(const std::string& path, std::vector<std::string>* warnings) {
    const DicomFile f(path, true);
    DicomObject o = describe(f);
    if (warnings) warnings->insert(warnings->end(), f.warnings().begin(), f.warnings().end());
    return o;
}

DicomCatalog read_dicom_catalog(const std::string& folder) {
    namespace fs = std::filesystem;
    if (!fs::is_directory(folder)) throw InputError(folder + ": not a folder");
    DicomCatalog c;
    c.folder = folder;
    std::map<std::string, std::size_t> series_index;
    std::vector<std::string> files;
    try {
        files = dicom_files_in(folder, true);
    } catch (const InputError&) {
        throw InputError(folder +
                         ": holds no DICOM files (a plan's export folder holds an RT "
                         "Dose, and usually an RT Plan, an RT Structure Set and a CT series)");
    }
    for (const std::string& path : files) {
        std::unique_ptr<DicomFile> f;
        try {
            f = std::make_unique<DicomFile>(path, true);
        } catch (const InputError&) {
            ++c.unreadable;
            continue;
        }
        DicomObject o = describe(*f);
        c.warnings.insert(c.warnings.end(), f->warnings().begin(), f->warnings().end());
        if (o.kind == DicomKind::ct) {
            auto it = series_index.find(o.series);
            if (it == series_index.end()) {
                it = series_index.emplace(o.series, c.series.size()).first;
                c.series.push_back(CtSeries{o.series,
                                            fs::path(path).parent_path().string(),
                                            o.frame_of_reference,
                                            o.description,
                                            {}});
            }
            CtSeries& s = c.series[it->second];
            s.files.push_back(path);
            if (fs::path(path).parent_path().string() != s.folder) s.folder.clear();
        } else if (o.kind != DicomKind::other) {
            c.objects.push_back(std::move(o));
        }
    }
    // One object per SOP Instance UID: the copy with the shortest path (nearest the top).
    std::map<std::string, std::size_t> first;
    std::vector<DicomObject> unique;
    const auto depth = [](const std::string& p) { return std::count(p.begin(), p.end(), '/'); };
    for (DicomObject& o : c.objects) {
        const auto it = o.sop_instance.empty() ? first.end() : first.find(o.sop_instance);
        if (it == first.end()) {
            first[o.sop_instance] = unique.size();
            unique.push_back(std::move(o));
            continue;
        }
        DicomObject& kept = unique[it->second];
        if (depth(o.path) < depth(kept.path)) std::swap(kept, o);
        c.duplicates.push_back(o.path);
    }
    c.objects = std::move(unique);
    return c;
}

PlanFiles choose_plan_files(const DicomCatalog& c) {
    std::vector<const DicomObject*> doses, plans, sets;
    for (const DicomObject& o : c.objects) {
        if (o.kind == DicomKind::rt_dose) doses.push_back(&o);
        if (o.kind == DicomKind::rt_plan) plans.push_back(&o);
        if (o.kind == DicomKind::rt_structure_set) sets.push_back(&o);
    }
    PlanFiles out;
    if (!c.duplicates.empty())
        out.choices.push_back(std::to_string(c.duplicates.size()) +
                              " files ignored: copies of an object another file holds (same SOP "
                              "Instance UID), e.g. " +
                              c.duplicates.front());
    if (doses.empty())
        throw InputError(c.folder + ": holds no RT Dose (it holds " + std::to_string(plans.size()) +
                         " RT Plans, " + std::to_string(sets.size()) + " RT Structure Sets and " +
                         std::to_string(c.series.size()) +
                         " CT series); give one with --dose FILE");
    // The dose.
    const DicomObject* dose = nullptr;
    if (doses.size() == 1) {
        dose = doses[0];
        out.choices.push_back("RT Dose " + dose->path + ": the only one");
    } else {
        std::vector<const DicomObject*> plan_sums;
        for (const DicomObject* d : doses)
            if (d->summation == "PLAN") plan_sums.push_back(d);
        if (plan_sums.size() != 1)
            throw InputError(c.folder + ": holds " + std::to_string(doses.size()) +
                             " RT Doses and " + std::to_string(plan_sums.size()) +
                             " of them sum the whole plan: " + names(doses) +
                             "; give the one to draw with --dose FILE");
        dose = plan_sums[0];
        out.choices.push_back("RT Dose " + dose->path + ": the only PLAN summation of " +
                              std::to_string(doses.size()));
    }
    out.dose = dose->path;
    // The plan.
    const DicomObject* plan = by_instance(plans, dose->references);
    if (plan) {
        out.choices.push_back("RT Plan " + plan->path + ": the dose references it");
    } else if (plans.size() == 1) {
        plan = plans[0];
        out.choices.push_back("RT Plan " + plan->path + ": the only one (the dose references " +
                              (dose->references.empty() ? "none" : "another") + ")");
    } else if (plans.size() > 1) {
        out.choices.push_back("no RT Plan: the dose references none of the " +
                              std::to_string(plans.size()) + " in the folder (" + names(plans) +
                              ")");
    }
    if (plan && !dose->frame_of_reference.empty() && !plan->frame_of_reference.empty() &&
        plan->frame_of_reference != dose->frame_of_reference)
        throw InputError(plan->path + ": the plan's Frame of Reference " +
                         plan->frame_of_reference + " differs from the dose's " +
                         dose->frame_of_reference + " (" + dose->path +
                         "); they are not of one patient frame");
    if (plan) out.plan = plan->path;
    // The structure set.
    const std::string frame = dose->frame_of_reference;
    const DicomObject* set = plan ? by_instance(sets, plan->references) : nullptr;
    if (set) {
        out.choices.push_back("RT Structure Set " + set->path + ": the plan references it");
    } else if (!sets.empty()) {
        std::vector<const DicomObject*> same;
        for (const DicomObject* s : sets)
            if (frame.empty() || s->frame_of_reference == frame) same.push_back(s);
        if (same.size() == 1) {
            set = same[0];
            out.choices.push_back("RT Structure Set " + set->path +
                                  ": the only one in the dose's Frame of Reference");
        } else if (same.size() > 1) {
            throw InputError(c.folder + ": holds " + std::to_string(same.size()) +
                             " RT Structure Sets in the dose's Frame of Reference and no plan "
                             "references one: " +
                             names(same));
        } else {
            set = sets[0];  // refused just below, naming both frames
        }
    }
    if (set) {
        if (!frame.empty() && !set->frame_of_reference.empty() && set->frame_of_reference != frame)
            throw InputError(set->path + ": the structure set's Frame of Reference " +
                             set->frame_of_reference + " differs from the dose's " + frame + " (" +
                             dose->path + "); they do not share a patient frame");
        out.structures = set->path;
    }
    // The CT series.
    const CtSeries* ct = nullptr;
    if (set)
        for (const std::string& uid : set->referenced_series)
            for (const CtSeries& s : c.series)
                if (!uid.empty() && s.uid == uid) ct = &s;
    if (ct) {
        out.choices.push_back("CT series " + ct->uid + " (" + std::to_string(ct->files.size()) +
                              " slices): the structure set references it");
    } else {
        std::vector<const CtSeries*> same;
        for (const CtSeries& s : c.series)
            if (frame.empty() || s.frame_of_reference == frame) same.push_back(&s);
        if (same.size() == 1) {
            ct = same[0];
            out.choices.push_back("CT series " + ct->uid + " (" + std::to_string(ct->files.size()) +
                                  " slices): the only one in the dose's Frame of Reference");
        } else if (same.size() > 1) {
            std::string list;
            for (const CtSeries* s : same)
                list += (list.empty() ? "" : ", ") + s->uid + " (" +
                        std::to_string(s->files.size()) + " slices)";
            throw InputError(c.folder + ": holds " + std::to_string(same.size()) +
                             " CT series in the dose's Frame of Reference and no structure set "
                             "references one: " +
                             list);
        }
    }
    if (ct) {
        if (set && !set->frame_of_reference.empty() && !ct->frame_of_reference.empty() &&
            ct->frame_of_reference != set->frame_of_reference)
            throw InputError(set->path + ": the structure set's Frame of Reference " +
                             set->frame_of_reference + " differs from the CT's " +
                             ct->frame_of_reference);
        if (ct->folder.empty())
            throw InputError(c.folder + ": CT series " + ct->uid +
                             " is spread over several folders; expected one folder per series");
    }
    out.ct = ct;
    return out;
}

}  // namespace isoink
