// Writes small seed inputs for the fuzz corpora into DIR/<target>/: NRRD files of every sample
// type (raw and gzip, both byte orders), MetaImage and NIfTI files, raw bytes, a shrunken RT
// Dose made from a real one (given as the second argument, optional), and plan folders (CT,
// dose, plan, structure set, each joined into one input) whose references are whole, loop or
// point at nothing. The real data files are
// copied beside these by fuzz/run.sh.
//
// usage: fuzz_make_seeds DIR [RTDOSE.dcm]
#include "dicom_writer.h"
#include "fuzz_input.h"
#include "volume/load_volume.h"
#include "volume/phantoms.h"

#include <dcmtk/dcmdata/dctk.h>
#include <nifti1_io.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace isoink;
namespace fs = std::filesystem;

namespace {

void write_file(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

void nrrd_seeds(const std::string& dir) {
    const Volume sphere = make_phantom("sphere", {{"size", 6}, {"extent_mm", 6}, {"radius_mm", 2}});
    write_nrrd(sphere, dir + "/sphere_gz.nrrd");
    write_nrrd(sphere, dir + "/sphere_raw_be.nrrd", NrrdWriteOptions{false, true});
    const SampleType types[] = {SampleType::uint8, SampleType::int16, SampleType::uint16,
                                SampleType::float64};
    for (SampleType t : types) {
        Grid g;
        g.dims = ivec3(3, 2, 2);
        g.spacing = vec3(1.0, 2.0, 3.0);
        Volume v(g, t);
        std::memset(v.samples<unsigned char>(), 7, v.byte_count());
        write_nrrd(v, dir + "/tiny_" + std::to_string(int(t)) + ".nrrd",
                   NrrdWriteOptions{false, false});
    }
    // Sizes whose byte count wraps to 0 in 64 bits (2^29 · 2^29 · 32 · 2 bytes).
    write_file(dir + "/size_wraps.nrrd",
               "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 536870912 536870912 32\n"
               "endian: little\nencoding: raw\n\n0123456789");
}

void metaimage_seeds(const std::string& dir) {
    std::string data(27, '\0');
    for (int i = 0; i < 27; ++i) data[std::size_t(i)] = char(i * 9);
    write_file(dir + "/cube.mha",
               "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
               "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = -1 -1 -1\nElementSpacing = 1 1 2\n"
               "DimSize = 3 3 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" +
                   data);
    std::string shorts(16, '\0');
    write_file(dir + "/be_short.mha",
               "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = True\n"
               "DimSize = 2 2 2\nElementType = MET_SHORT\nElementDataFile = LOCAL\n" +
                   shorts);
    write_file(dir + "/size_wraps.mha",
               "ObjectType = Image\nNDims = 3\nDimSize = 536870912 536870912 32\n"
               "ElementType = MET_USHORT\nElementDataFile = LOCAL\n0123456789");
}

void nifti_seeds(const std::string& dir) {
    for (int dt : {DT_UINT8, DT_INT16, DT_FLOAT32}) {
        int dims[8] = {3, 3, 2, 2, 1, 1, 1, 1};
        nifti_image* nim = nifti_make_new_nim(dims, dt, 1);
        nim->sform_code = 1;
        nim->sto_xyz.m[0][0] = 2.0f;
        nim->sto_xyz.m[1][1] = -1.0f;
        nim->sto_xyz.m[2][2] = 1.5f;
        nim->sto_xyz.m[0][3] = 10.0f;
        nim->scl_slope = dt == DT_INT16 ? 0.5f : 0.0f;
        const std::string path = dir + "/tiny_" + std::to_string(dt) + ".nii";
        nifti_set_filenames(nim, path.c_str(), 0, 1);
        nifti_image_write(nim);
        nifti_image_free(nim);
    }
}

void raw_seeds(const std::string& dir) {
    std::string bytes;
    for (int i = 0; i < 8 + 64; ++i) bytes += char(i * 37 + 11);
    bytes[0] = 3;
    bytes[1] = 3;
    bytes[2] = 3;
    write_file(dir + "/layout_and_data.raw", bytes);
}

// The real dose cut down to a 4 × 3 grid of 3 frames, so each run of the target is fast.
void dose_seed(const std::string& dir, const std::string& real) {
    DcmFileFormat ff;
    if (!ff.loadFile(real.c_str()).good()) {
        std::fprintf(stderr, "fuzz_make_seeds: cannot read %s; no dose seed\n", real.c_str());
        return;
    }
    DcmDataset* d = ff.getDataset();
    d->putAndInsertUint16(DCM_Rows, 3);
    d->putAndInsertUint16(DCM_Columns, 4);
    d->putAndInsertString(DCM_NumberOfFrames, "3");
    d->putAndInsertString(DCM_GridFrameOffsetVector, "0\\3\\6");
    Uint16 pixels[36];
    for (int i = 0; i < 36; ++i) pixels[i] = Uint16(i * 1000);
    d->putAndInsertUint16Array(DCM_PixelData, pixels, 36);
    ff.saveFile((dir + "/small_dose.dcm").c_str(), EXS_LittleEndianExplicit);
}

// A plan folder written with the tests' DICOM writer, then joined into one input (files in
// name order). `refs` per object: dose, plan, structure set, CT; `drop` deletes an attribute
// from every file (a missing UID).
struct PlanRefs {
    test::DicomRefs dose, plan, structures, ct;
};
void plan_seed(const std::string& path, const PlanRefs& r, const DcmTagKey* drop = nullptr,
               bool second_dose = false) {
    const std::string dir = path + ".d";
    fs::remove_all(dir);
    fs::create_directories(dir);
    test::DicomGrid g;
    g.dims = ivec3(4, 4, 3);
    g.spacing = vec3(4.0, 4.0, 3.0);
    const auto ball = [](const vec3& p) { return 40.0 - glm::length(p - vec3(6.0, 6.0, 3.0)); };
    test::write_ct_series(dir, g, ball, "HFS", r.ct);
    test::write_rt_dose(
        dir + "/RD.dcm", g, [&](const vec3& p) { return ball(p) * 0.5; }, 0.001, r.dose);
    if (second_dose) test::write_rt_dose(dir + "/RD2.dcm", g, ball, 0.002, {});
    test::write_rt_plan(dir + "/RP.dcm", 60.0, vec3(6.0, 6.0, 3.0), r.plan);
    test::TestRoi ptv{"PTV",
                      "PTV",
                      {255, 0, 0},
                      true,
                      test::circle_stack(vec3(6.0, 6.0, 0.0), 4.0, 0.0, 3.0, 3, 8)};
    test::write_structure_set(dir + "/RS.dcm", {ptv}, r.structures);
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    std::string joined;
    for (const fs::path& f : files) {
        if (drop) {
            DcmFileFormat ff;
            if (ff.loadFile(f.c_str()).good()) {
                ff.getDataset()->findAndDeleteElement(*drop, true, true);
                ff.saveFile(f.c_str(), EXS_LittleEndianExplicit);
            }
        }
        std::ifstream in(f, std::ios::binary);
        std::stringstream bytes;
        bytes << in.rdbuf();
        if (!joined.empty()) joined += fuzz::file_separator;
        joined += bytes.str();
    }
    write_file(path, joined);
    fs::remove_all(dir);
}

void catalog_seeds(const std::string& dir) {
    const std::string frame = "1.2.826.0.1.3680043.10.543.7.1",
                      ct = "1.2.826.0.1.3680043.10.543.7.2", rs = "1.2.826.0.1.3680043.10.543.7.3",
                      rp = "1.2.826.0.1.3680043.10.543.7.4", rd = "1.2.826.0.1.3680043.10.543.7.5";
    PlanRefs whole;
    whole.ct = {"", ct, frame, "", ""};
    whole.structures = {rs, "", frame, "", ct};
    whole.plan = {rp, "", frame, rs, ""};
    whole.dose = {rd, "", frame, rp, ""};
    plan_seed(dir + "/whole.plan", whole);
    PlanRefs loop = whole;  // the plan references the dose, the dose the plan
    loop.plan.referenced_sop = rd;
    plan_seed(dir + "/loop.plan", loop);
    PlanRefs self = whole;  // the plan references itself
    self.plan.referenced_sop = rp;
    plan_seed(dir + "/self.plan", self);
    PlanRefs nothing = whole;  // the dose's plan references nothing; the structures no series
    nothing.plan.referenced_sop = "1.2.3.4.5.6.7.8.9";
    nothing.structures.referenced_series = "9.8.7";
    plan_seed(dir + "/dangling.plan", nothing);
    PlanRefs frames = whole;  // the structure set in another Frame of Reference
    frames.structures.frame = "1.2.826.0.1.3680043.10.543.7.99";
    plan_seed(dir + "/other_frame.plan", frames);
    const DcmTagKey sop = DCM_SOPInstanceUID, frame_of_reference = DCM_FrameOfReferenceUID;
    plan_seed(dir + "/no_sop_uids.plan", whole, &sop);
    plan_seed(dir + "/no_frame.plan", whole, &frame_of_reference);
    plan_seed(dir + "/two_doses.plan", whole, nullptr, true);
}

// The batch target's first byte: even, a manifest; odd, an output pattern and --grid values.
void batch_seeds(const std::string& dir) {
    write_file(
        dir + "/manifest.jsonl",
        std::string(1, '\0') +
            "# two jobs\n"
            R"({"scene": "a.json", "output": "out/a.png", "report": "out/a.json"})"
            "\n\n"
            R"({"scene": "a.json", "set": {"camera.orbit.azimuth_deg": 90, "lines.suggestive": false}, "output": "out/b.png"})"
            "\n");
    write_file(dir + "/grid.txt", std::string(1, '\1') +
                                      "out/{index:04d}.png\n"
                                      "camera.orbit.azimuth_deg=0,45,90\n"
                                      "surfaces[0].isovalue=-1,0.5\n"
                                      "lines.suggestive_threshold=0.05,0.2\n");
}

// Scenes as the Python module receives them, over its two arrays "ct" and "dose".
void python_scene_seeds(const std::string& dir) {
    write_file(dir + "/arrays.json", R"({
      "surfaces": [ { "volume": "dose", "isovalue": 5, "opacity": 0.4,
                      "texture": { "type": "strokes" } },
                    { "volume": "ct", "isovalue": 0, "role": "target" } ],
      "lines": { "suggestive": true, "planes": [ { "axis": "z", "offset_mm": 4 } ] },
      "camera": { "orbit": { "azimuth_deg": 30, "elevation_deg": 20 } },
      "image": { "width": 32, "height": 24 }
    })");
    write_file(dir + "/entries.json", R"({
      "volumes": { "dose": { "nan": "zero", "prescription_gy": 10 } },
      "surfaces": [ { "volume": "dose", "isovalue_percent": 50 } ],
      "slices": [ { "volume": "ct", "orientation": "axial" } ]
    })");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: fuzz_make_seeds DIR [RTDOSE.dcm]\n");
        return 2;
    }
    const std::string root = argv[1];
    for (const char* t : {"nrrd", "metaimage", "nifti", "raw", "dicom_dose", "dicom_structure",
                          "dicom_catalog", "scene", "batch", "python_scene"})
        fs::create_directories(root + "/" + t);
    nrrd_seeds(root + "/nrrd");
    metaimage_seeds(root + "/metaimage");
    nifti_seeds(root + "/nifti");
    raw_seeds(root + "/raw");
    catalog_seeds(root + "/dicom_catalog");
    batch_seeds(root + "/batch");
    python_scene_seeds(root + "/python_scene");
    if (argc > 2) dose_seed(root + "/dicom_dose", argv[2]);
    return 0;
}
