// Writes small seed inputs for the fuzz corpora into DIR/<target>/: NRRD files of every sample
// type (raw and gzip, both byte orders), MetaImage and NIfTI files, raw bytes, and a shrunken RT
// Dose made from a real one (given as the second argument, optional). The real data files are
// copied beside these by fuzz/run.sh.
//
// usage: fuzz_make_seeds DIR [RTDOSE.dcm]
#include "volume/load_volume.h"
#include "volume/phantoms.h"

#include <dcmtk/dcmdata/dctk.h>
#include <nifti1_io.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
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

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: fuzz_make_seeds DIR [RTDOSE.dcm]\n");
        return 2;
    }
    const std::string root = argv[1];
    for (const char* t :
         {"nrrd", "metaimage", "nifti", "raw", "dicom_dose", "dicom_structure", "scene"})
        fs::create_directories(root + "/" + t);
    nrrd_seeds(root + "/nrrd");
    metaimage_seeds(root + "/metaimage");
    nifti_seeds(root + "/nifti");
    raw_seeds(root + "/raw");
    if (argc > 2) dose_seed(root + "/dicom_dose", argv[2]);
    return 0;
}
