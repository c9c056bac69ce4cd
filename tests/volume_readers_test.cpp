// Readers against the samples and geometry that were written, for every type and encoding, and
// the errors malformed, truncated and oversized files give.
#include "core/error.h"
#include "core/memory.h"
#include "core/simd.h"
#include "test_util.h"
#include "volume/finite_scan.h"
#include "volume/load_volume.h"

#include <gtest/gtest.h>
#include <nifti1_io.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

namespace isoink {
namespace {

const SampleType all_types[] = {SampleType::uint8,   SampleType::int8,   SampleType::uint16,
                                SampleType::int16,   SampleType::uint32, SampleType::int32,
                                SampleType::float32, SampleType::float64};

// A 5×4×3 volume whose samples use each type's range: negatives, large values, fractions.
Volume test_volume(SampleType type) {
    Grid g;
    g.dims = ivec3(5, 4, 3);
    g.spacing = vec3(0.5, 1.25, 3.0);
    g.origin = vec3(-10, 20.5, 7);
    // A rotation of 30° about z, with the j and k axes swapped: not the identity, not diagonal.
    const double c = std::cos(glm::radians(30.0)), s = std::sin(glm::radians(30.0));
    g.direction = mat3(vec3(c, s, 0), vec3(0, 0, 1), vec3(s, -c, 0));
    Volume v(g, type);
    int n = 0;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 5; ++i, ++n) {
                double x = n * 7 % 60;
                if (type == SampleType::int8 || type == SampleType::int16 ||
                    type == SampleType::int32)
                    x -= 30;
                if (type == SampleType::uint16) x *= 1000;
                if (type == SampleType::uint32) x *= 70000000.0;
                if (type == SampleType::int32) x *= 7000000.0;
                if (is_floating(type)) x = x * 0.37 - 5.5;
                v.set_value(i, j, k, x);
            }
    return v;
}

void expect_same(const Volume& a, const Volume& b) {
    ASSERT_EQ(a.dims(), b.dims());
    ASSERT_EQ(a.type(), b.type());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.byte_count()), 0);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(a.grid().spacing[c], b.grid().spacing[c], 1e-9);
        EXPECT_NEAR(a.grid().origin[c], b.grid().origin[c], 1e-9);
        for (int r = 0; r < 3; ++r)
            EXPECT_NEAR(a.grid().direction[c][r], b.grid().direction[c][r], 1e-9);
    }
}

TEST(NrrdReader, RoundTripsEveryTypeEncodingAndByteOrder) {
    const std::string dir = test::scratch_dir("nrrd_rt");
    for (SampleType type : all_types)
        for (bool gzip : {false, true})
            for (bool big : {false, true}) {
                SCOPED_TRACE(std::string(sample_type_name(type)) + (gzip ? " gzip" : " raw") +
                             (big ? " big" : " little"));
                const Volume v = test_volume(type);
                const std::string path = dir + "/v.nrrd";
                write_nrrd(v, path, {gzip, big});
                expect_same(v, read_nrrd(path));
            }
}

// Raw samples larger than many read chunks (2 MiB) arrive whole and in place, whatever the byte
// order: 21 MB of uint32 whose every sample is its own index, with a header of odd length before.
TEST(NrrdReader, LargeRawBlocksReadInChunksArriveInPlace) {
    const std::string dir = test::scratch_dir("nrrd_large");
    Grid g;
    g.dims = ivec3(181, 173, 171);  // 5.35 M samples: two whole chunks and part of a third
    Volume v(g, SampleType::uint32);
    std::uint32_t* p = v.samples<std::uint32_t>();
    for (std::uint64_t n = 0; n < g.voxel_count(); ++n) p[n] = std::uint32_t(n * 2654435761u);
    for (bool big : {false, true}) {
        SCOPED_TRACE(big ? "big endian" : "little endian");
        write_nrrd(v, dir + "/v.nrrd", {false, big});
        expect_same(v, read_nrrd(dir + "/v.nrrd"));
    }
}

TEST(NrrdReader, DetachedHeaderWithByteSkipAndBigEndianPlacesSamples) {
    const std::string dir = test::scratch_dir("nhdr");
    // 3×2×2 int16, big-endian, after 13 junk bytes; axes stored k-fastest-in-world (a permutation).
    std::vector<unsigned char> bytes(13, 0xAB);
    for (int n = 0; n < 12; ++n) {
        const std::int16_t value = std::int16_t(n * 100 - 500);
        bytes.push_back((unsigned char)((std::uint16_t(value) >> 8) & 0xFF));
        bytes.push_back((unsigned char)(std::uint16_t(value) & 0xFF));
    }
    test::write_bytes(dir + "/data.raw", bytes.data(), bytes.size());
    test::write_text(dir + "/v.nhdr",
                     "NRRD0004\ntype: short\ndimension: 3\nspace: left-posterior-superior\n"
                     "sizes: 3 2 2\nspace directions: (0,0,2) (0,-1.5,0) (4,0,0)\n"
                     "space origin: (1,2,3)\nendian: big\nencoding: raw\nbyte skip: 13\n"
                     "data file: data.raw\n");
    const Volume v = read_nrrd(dir + "/v.nhdr");
    ASSERT_EQ(v.dims(), ivec3(3, 2, 2));
    EXPECT_EQ(v.type(), SampleType::int16);
    EXPECT_EQ(v.value(2, 1, 1), 11 * 100 - 500);
    EXPECT_EQ(v.value(1, 0, 1), 7 * 100 - 500);
    // Voxel (i, j, k) sits at origin + i (0,0,2) + j (0,−1.5,0) + k (4,0,0).
    const vec3 w = v.grid().index_to_world(vec3(2, 1, 1));
    EXPECT_NEAR(w.x, 1 + 4, 1e-12);
    EXPECT_NEAR(w.y, 2 - 1.5, 1e-12);
    EXPECT_NEAR(w.z, 3 + 4, 1e-12);
    const vec3 back = v.grid().world_to_index(w);
    EXPECT_NEAR(glm::length(back - vec3(2, 1, 1)), 0.0, 1e-12);
}

TEST(NrrdReader, RasSpaceBecomesLps) {
    const std::string dir = test::scratch_dir("ras");
    const unsigned char data[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    test::write_bytes(dir + "/d.raw", data, 8);
    test::write_text(
        dir + "/v.nhdr",
        "NRRD0004\ntype: uchar\ndimension: 3\nspace: right-anterior-superior\nsizes: 2 2 2\n"
        "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (10,20,30)\n"
        "encoding: raw\ndata file: d.raw\n");
    const Volume v = read_nrrd(dir + "/v.nhdr");
    const vec3 w = v.grid().index_to_world(vec3(1, 1, 1));
    EXPECT_NEAR(w.x, -11, 1e-12);  // RAS x = 11 is LPS x = −11
    EXPECT_NEAR(w.y, -21, 1e-12);
    EXPECT_NEAR(w.z, 31, 1e-12);
}

TEST(NrrdReader, TruncatedRawDataIsRefusedBeforeReading) {
    const std::string dir = test::scratch_dir("trunc");
    const std::vector<unsigned char> data(100, 1);
    test::write_bytes(dir + "/d.raw", data.data(), data.size());
    test::write_text(dir + "/v.nhdr",
                     "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 10 10 10\n"
                     "endian: little\nencoding: raw\ndata file: d.raw\n");
    try {
        read_nrrd(dir + "/v.nhdr");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("v.nhdr"), std::string::npos) << m;
        EXPECT_NE(m.find("2000 bytes"), std::string::npos) << m;
        EXPECT_NE(m.find("holds 100"), std::string::npos) << m;
    }
}

TEST(NrrdReader, TruncatedGzipDataIsAnError) {
    const std::string dir = test::scratch_dir("truncgz");
    const Volume v = test_volume(SampleType::float32);
    write_nrrd(v, dir + "/v.nrrd", {true, false});
    const auto size = std::filesystem::file_size(dir + "/v.nrrd");
    std::filesystem::resize_file(dir + "/v.nrrd", size - 40);
    EXPECT_THROW(read_nrrd(dir + "/v.nrrd"), InputError);
}

// Gzip as other tools write it: several members one after another (pigz, `cat a.gz b.gz`), and
// a stream holding more than the header's samples (its first bytes are the samples, as Teem and
// ITK read it); a cut stream names the file and what was expected.
TEST(NrrdReader, GzipMembersExtraDataAndCutStreams) {
    const std::string dir = test::scratch_dir("gzmembers");
    const Volume v = test_volume(SampleType::int16);
    const auto* bytes = static_cast<const unsigned char*>(v.data());
    const std::size_t half = v.byte_count() / 2;
    auto gz = [&](const std::string& name,
                  std::initializer_list<std::pair<std::size_t, std::size_t>> parts) {
        for (const auto& [from, to] : parts) {
            gzFile f = gzopen((dir + "/" + name).c_str(), "ab");
            ASSERT_NE(f, nullptr);
            ASSERT_EQ(gzwrite(f, bytes + from, unsigned(to - from)), int(to - from));
            gzclose(f);
        }
    };
    auto header = [&](const std::string& name, const std::string& data) {
        test::write_text(dir + "/" + name,
                         "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nendian: little\n"
                         "encoding: gzip\ndata file: " +
                             data + "\n");
    };
    gz("two.gz", {{0, half}, {half, v.byte_count()}});
    header("two.nhdr", "two.gz");
    gz("more.gz", {{0, v.byte_count()}, {0, v.byte_count()}});  // twice the samples
    header("more.nhdr", "more.gz");
    {
        std::vector<unsigned char> twice(bytes, bytes + v.byte_count());
        twice.insert(twice.end(), bytes, bytes + v.byte_count());
        gzFile f = gzopen((dir + "/big.gz").c_str(), "wb");  // one member, twice the samples
        ASSERT_EQ(gzwrite(f, twice.data(), unsigned(twice.size())), int(twice.size()));
        gzclose(f);
        header("big.nhdr", "big.gz");
    }
    for (const char* name : {"two.nhdr", "more.nhdr", "big.nhdr"}) {
        const Volume r = read_nrrd(dir + "/" + name);
        ASSERT_EQ(r.byte_count(), v.byte_count()) << name;
        EXPECT_EQ(std::memcmp(r.data(), v.data(), v.byte_count()), 0) << name;
    }
    // The two members with the second one cut: not enough samples.
    const auto size = std::filesystem::file_size(dir + "/two.gz");
    std::filesystem::resize_file(dir + "/two.gz", size - 30);
    try {
        read_nrrd(dir + "/two.nhdr");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("two.nhdr"), std::string::npos) << m;
        EXPECT_NE(m.find("truncated or corrupt"), std::string::npos) << m;
        EXPECT_NE(m.find(std::to_string(v.byte_count()) + " bytes of samples"), std::string::npos)
            << m;
    }
}

TEST(NrrdReader, HugeClaimsAreRefusedBeforeAllocating) {
    const std::string dir = test::scratch_dir("huge");
    test::write_text(dir + "/v.nrrd",
                     "NRRD0004\ntype: float\ndimension: 3\nsizes: 4000 4000 4000\n"
                     "endian: little\nencoding: raw\n\n0123456789");
    try {
        read_nrrd(dir + "/v.nrrd");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("memory limit"), std::string::npos) << e.what();
    }
    // Beyond isoink's cap of 2^36 voxels, whatever the memory limit.
    test::write_text(dir + "/u.nrrd",
                     "NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\n"
                     "endian: little\nencoding: raw\n\n0123456789");
    try {
        read_nrrd(dir + "/u.nrrd");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("2^36 voxels"), std::string::npos) << e.what();
    }
    // Under the limit but far more than the file: the size check names both.
    test::write_text(dir + "/w.nrrd",
                     "NRRD0004\ntype: float\ndimension: 3\nsizes: 200 200 200\n"
                     "endian: little\nencoding: gzip\n\nxxxxxxxxxxxx");
    try {
        read_nrrd(dir + "/w.nrrd");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("compressed bytes"), std::string::npos) << e.what();
    }
}

// 2^29 × 2^29 × 32 uint16 samples are 2^64 bytes: a product that wraps to 0 in 64 bits. Every
// reader, and every Volume however made, must refuse it by the one checked count.
TEST(VolumeSize, ByteCountsThatWouldWrapAreRefusedEverywhere) {
    Grid g;
    g.dims = ivec3(1 << 29, 1 << 29, 32);
    EXPECT_EQ(g.voxel_count() * 2, 0u)
        << "the unchecked product wraps, so the test means something";
    EXPECT_THROW(g.byte_count(SampleType::uint16, "g"), InputError);
    g.dims = ivec3(1 << 12, 1 << 12, 1 << 12);  // exactly 2^36: the largest volume accepted
    EXPECT_EQ(g.byte_count(SampleType::float64, "g"), std::uint64_t(1) << 39);
    g.dims.z += 1;
    EXPECT_THROW(g.checked_voxel_count("g"), InputError);
    g.dims = ivec3(4, 0, 4);
    EXPECT_THROW(g.checked_voxel_count("g"), InputError);
    // Samples owned elsewhere (the Python module's numpy arrays) are checked as well.
    g.dims = ivec3(1 << 29, 1 << 29, 32);
    std::shared_ptr<void> one(std::malloc(1), std::free);
    EXPECT_THROW(Volume(g, SampleType::uint16, one), InputError);
    EXPECT_THROW(Volume(g, SampleType::uint16, std::malloc(1)), InputError);  // freed, not leaked

    const std::string dir = test::scratch_dir("wrap");
    test::write_text(dir + "/v.nrrd",
                     "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 536870912 536870912 32\n"
                     "endian: little\nencoding: raw\n\n0123456789");
    test::write_text(dir + "/v.mha",
                     "ObjectType = Image\nNDims = 3\nDimSize = 536870912 536870912 32\n"
                     "ElementType = MET_USHORT\nElementDataFile = LOCAL\n0123456789");
    for (const char* name : {"v.nrrd", "v.mha"}) {
        try {
            load_volume(dir + "/" + name);
            ADD_FAILURE() << name << ": expected an error";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("2^36"), std::string::npos) << e.what();
        }
    }
    RawLayout layout;
    layout.dims = ivec3(1 << 29, 1 << 29, 32);
    layout.type = SampleType::uint16;
    LoadOptions raw;
    raw.raw = layout;
    EXPECT_THROW(load_volume(dir + "/v.nrrd", raw), InputError);
}

TEST(NrrdReader, MalformedHeadersNameTheFile) {
    const std::string dir = test::scratch_dir("bad");
    const std::pair<const char*, const char*> cases[] = {
        {"a.nrrd", "this is not a nrrd\n"},
        {"b.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2\nencoding: raw\n\n"},
        {"c.nrrd", "NRRD0004\ntype: banana\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n"},
        {"d.nrrd", "NRRD0004\ntype: float\ndimension: 4\nsizes: 2 2 2 2\nencoding: raw\n\n"},
    };
    for (const auto& [name, text] : cases) {
        test::write_text(dir + "/" + name, text);
        try {
            read_nrrd(dir + "/" + name);
            ADD_FAILURE() << name << ": expected an error";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
            EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos)
                << "one line: " << e.what();
        }
    }
}

// NIfTI written with nifticlib itself: sform placement, RAS → LPS, every type, .nii and .nii.gz.
TEST(NiftiReader, RoundTripsTypesAndPlacement) {
    const std::string dir = test::scratch_dir("nifti");
    const std::pair<SampleType, int> types[] = {
        {SampleType::uint8, DT_UINT8},     {SampleType::int8, DT_INT8},
        {SampleType::uint16, DT_UINT16},   {SampleType::int16, DT_INT16},
        {SampleType::uint32, DT_UINT32},   {SampleType::int32, DT_INT32},
        {SampleType::float32, DT_FLOAT32}, {SampleType::float64, DT_FLOAT64}};
    for (const auto& [type, dt] : types)
        for (const char* ext : {".nii", ".nii.gz"}) {
            SCOPED_TRACE(std::string(sample_type_name(type)) + ext);
            const Volume v = test_volume(type);
            int dims[8] = {3, 5, 4, 3, 1, 1, 1, 1};
            nifti_image* nim = nifti_make_new_nim(dims, dt, 1);
            std::memcpy(nim->data, v.data(), v.byte_count());
            nim->sform_code = NIFTI_XFORM_SCANNER_ANAT;
            // sform in RAS: the LPS matrix with x and y rows negated.
            const mat3 m = v.grid().index_to_world_linear();
            for (int a = 0; a < 3; ++a) {
                nim->sto_xyz.m[0][a] = float(-m[a].x);
                nim->sto_xyz.m[1][a] = float(-m[a].y);
                nim->sto_xyz.m[2][a] = float(m[a].z);
            }
            nim->sto_xyz.m[0][3] = float(-v.grid().origin.x);
            nim->sto_xyz.m[1][3] = float(-v.grid().origin.y);
            nim->sto_xyz.m[2][3] = float(v.grid().origin.z);
            const std::string path = dir + "/v" + ext;
            nifti_set_filenames(nim, path.c_str(), 0, 1);
            nifti_image_write(nim);
            nifti_image_free(nim);
            const Volume r = load_volume(path);
            ASSERT_EQ(r.type(), type);
            EXPECT_EQ(std::memcmp(r.data(), v.data(), v.byte_count()), 0);
            for (const vec3 p : {vec3(0), vec3(4, 3, 2), vec3(1, 2, 0)}) {
                const vec3 a = r.grid().index_to_world(p), b = v.grid().index_to_world(p);
                EXPECT_NEAR(glm::length(a - b), 0.0, 1e-4);  // the sform is stored as float
            }
        }
}

TEST(NiftiReader, TruncatedFileIsRefused) {
    const std::string dir = test::scratch_dir("nifti_trunc");
    int dims[8] = {3, 20, 20, 20, 1, 1, 1, 1};
    nifti_image* nim = nifti_make_new_nim(dims, DT_FLOAT32, 1);
    const std::string path = dir + "/v.nii";
    nifti_set_filenames(nim, path.c_str(), 0, 1);
    nifti_image_write(nim);
    nifti_image_free(nim);
    std::filesystem::resize_file(path, 2000);
    try {
        load_volume(path);
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
}

TEST(MetaImageReader, ReadsAttachedDetachedAndCompressed) {
    const std::string dir = test::scratch_dir("mha");
    const Volume v = test_volume(SampleType::int16);
    const std::string geom =
        "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementSpacing = 0.5 1.25 3\n"
        "Offset = -10 20.5 7\nTransformMatrix = " +
        [&] {
            std::string s;
            for (int a = 0; a < 3; ++a)
                for (int c = 0; c < 3; ++c) s += std::to_string(v.grid().direction[a][c]) + " ";
            return s;
        }() +
        "\nElementType = MET_SHORT\n";
    // Attached, little-endian.
    std::string mha = geom + "BinaryDataByteOrderMSB = False\nElementDataFile = LOCAL\n";
    std::string bytes(static_cast<const char*>(v.data()), v.byte_count());
    test::write_text(dir + "/a.mha", mha + bytes);
    const Volume a = load_volume(dir + "/a.mha");
    EXPECT_EQ(std::memcmp(a.data(), v.data(), v.byte_count()), 0);
    EXPECT_NEAR(glm::length(a.grid().index_to_world(vec3(4, 3, 2)) -
                            v.grid().index_to_world(vec3(4, 3, 2))),
                0, 1e-5);
    // Detached, big-endian.
    std::string swapped = bytes;
    for (std::size_t i = 0; i + 1 < swapped.size(); i += 2) std::swap(swapped[i], swapped[i + 1]);
    test::write_text(dir + "/b.raw", swapped);
    test::write_text(dir + "/b.mhd",
                     geom + "ElementByteOrderMSB = True\nElementDataFile = b.raw\n");
    const Volume b = load_volume(dir + "/b.mhd");
    EXPECT_EQ(std::memcmp(b.data(), v.data(), v.byte_count()), 0);
    // Truncated detached data.
    test::write_text(dir + "/c.raw", bytes.substr(0, 50));
    test::write_text(dir + "/c.mhd", geom + "ElementDataFile = c.raw\n");
    EXPECT_THROW(load_volume(dir + "/c.mhd"), InputError);
    // A header without the data key.
    test::write_text(dir + "/d.mha", "ObjectType = Image\nNDims = 3\n");
    EXPECT_THROW(load_volume(dir + "/d.mha"), InputError);
}

TEST(RawReader, ReadsTheGivenLayoutAndRefusesShortFiles) {
    const std::string dir = test::scratch_dir("raw");
    const Volume v = test_volume(SampleType::uint16);
    std::string bytes(7, 'h');
    bytes += std::string(static_cast<const char*>(v.data()), v.byte_count());
    test::write_text(dir + "/v.raw", bytes);
    LoadOptions opt;
    opt.raw =
        RawLayout{ivec3(5, 4, 3), SampleType::uint16, vec3(0.5, 1.25, 3), vec3(1, 2, 3), false, 7};
    const Volume r = load_volume(dir + "/v.raw", opt);
    EXPECT_EQ(std::memcmp(r.data(), v.data(), v.byte_count()), 0);
    EXPECT_NEAR(r.grid().index_to_world(vec3(1, 1, 1)).z, 3 + 3, 1e-12);
    opt.raw->dims = ivec3(50, 4, 3);
    EXPECT_THROW(load_volume(dir + "/v.raw", opt), InputError);
}

TEST(NanPolicy, RefusesByDefaultAndReplacesOnRequest) {
    Volume v = test_volume(SampleType::float32);
    v.source = "test.nrrd";
    v.set_value(1, 2, 0, std::numeric_limits<double>::quiet_NaN());
    v.set_value(4, 0, 2, std::numeric_limits<double>::infinity());
    try {
        apply_nan_policy(v, {});
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("test.nrrd: 2 samples"), std::string::npos) << m;
        EXPECT_NE(m.find("1,2,0"), std::string::npos) << m;
    }
    EXPECT_EQ(apply_nan_policy(v, {true, -7.0}), 2u);
    EXPECT_EQ(v.value(1, 2, 0), -7.0);
    EXPECT_EQ(v.value(4, 0, 2), -7.0);
}

// Over many chunks (2^16 samples each) of float and double samples: every kind of non-finite
// value is counted wherever it sits (first, last, on a chunk's edges), the largest, smallest and
// subnormal finite values are not, and the first bad voxel is named.
TEST(NanPolicy, EveryNonFiniteValueIsFoundInEveryChunk) {
    for (SampleType type : {SampleType::float32, SampleType::float64}) {
        SCOPED_TRACE(sample_type_name(type));
        Grid g;
        g.dims = ivec3(64, 64, 50);  // 204 800 samples: 4 chunks, the last partial
        Volume v(g, type);
        v.source = "big.nrrd";
        const double big = type == SampleType::float32 ? std::numeric_limits<float>::max()
                                                       : std::numeric_limits<double>::max();
        const double tiny = type == SampleType::float32 ? std::numeric_limits<float>::denorm_min()
                                                        : std::numeric_limits<double>::denorm_min();
        for (int n = 0; n < 1000; ++n)
            v.set_value(n % 64, (n / 64) % 64, 10 + n % 40, n % 2 ? big : -tiny);
        const std::uint64_t bad_at[] = {65535, 65536, 131071, 150000, 204799};
        const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(),
                                     std::numeric_limits<double>::infinity(),
                                     -std::numeric_limits<double>::infinity(),
                                     -std::numeric_limits<double>::quiet_NaN(), 1.0 / 0.0};
        for (int b = 0; b < 5; ++b) {
            const std::uint64_t i = bad_at[b];
            v.set_value(int(i % 64), int(i / 64 % 64), int(i / 4096), bad_values[b]);
        }
        try {
            apply_nan_policy(v, {});
            FAIL() << "expected an error";
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find("big.nrrd: 5 samples"), std::string::npos) << m;
            EXPECT_NE(m.find("voxel 63,63,15"), std::string::npos) << m;  // sample 65535
        }
        EXPECT_EQ(apply_nan_policy(v, {true, 3.0}), 5u);
        for (std::uint64_t i : bad_at)
            EXPECT_EQ(v.value(int(i % 64), int(i / 64 % 64), int(i / 4096)), 3.0) << i;
        EXPECT_EQ(apply_nan_policy(v, {}), 0u);
    }
}

TEST(LoadVolume, UnknownExtensionAndMissingFileAreClearErrors) {
    EXPECT_THROW(load_volume("/nonexistent/x.nrrd"), InputError);
    const std::string dir = test::scratch_dir("ext");
    test::write_text(dir + "/v.xyz", "hello");
    try {
        load_volume(dir + "/v.xyz");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("unknown volume format"), std::string::npos);
    }
}

TEST(MemoryLimit, VolumesOverTheLimitAreRefused) {
    const auto saved = memory_limit_bytes();
    set_memory_limit_bytes(1 << 20);
    Grid g;
    g.dims = ivec3(128);
    EXPECT_THROW(Volume(g, SampleType::float32), InputError);
    set_memory_limit_bytes(saved);
}

// NIfTI written by isoink reads back as the same grid — a rotated, anisotropic one — and the same
// samples, in every type, through the sform (and the qform alone, as tools that ignore the
// sform read it).
TEST(NiftiWriter, RoundTripsARotatedGridInEveryType) {
    const std::string dir = test::scratch_dir("nifti_writer");
    Grid g;
    g.dims = ivec3(5, 4, 3);
    g.spacing = vec3(0.8, 1.5, 2.5);
    g.origin = vec3(-120.5, 33.25, -7.0);
    const double a = glm::radians(20.0);
    g.direction =
        mat3(vec3(std::cos(a), std::sin(a), 0), vec3(-std::sin(a), std::cos(a), 0), vec3(0, 0, 1));
    for (SampleType t :
         {SampleType::uint8, SampleType::int16, SampleType::float32, SampleType::float64}) {
        Volume v(g, t);
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 5; ++i) {
                    const std::size_t q = (std::size_t(k) * 4 + j) * 5 + i;
                    dispatch_sample_type(t, [&](auto tag) {
                        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
                        v.samples<T>()[q] = T(q % 97);
                        return 0;
                    });
                }
        for (const char* ext : {".nii", ".nii.gz"}) {
            const std::string path = dir + "/v" + std::to_string(int(t)) + ext;
            write_nifti(v, path);
            const Volume r = load_volume(path);
            ASSERT_EQ(r.type(), t) << path;
            ASSERT_EQ(r.dims(), g.dims);
            EXPECT_LT(glm::length(r.grid().origin - g.origin), 1e-4) << path;
            EXPECT_LT(glm::length(r.grid().spacing - g.spacing), 1e-5) << path;
            for (int c = 0; c < 3; ++c)
                EXPECT_LT(glm::length(r.grid().direction[c] - g.direction[c]), 1e-5) << path;
            for (int q = 0; q < 60; ++q)
                EXPECT_EQ(r.value(q % 5, (q / 5) % 4, q / 20), double(q % 97)) << path;
        }
    }
    // The qform agrees with the sform.
    nifti_image* nim = nifti_image_read((dir + "/v6.nii").c_str(), 0);
    ASSERT_NE(nim, nullptr);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(nim->qto_xyz.m[r][c], nim->sto_xyz.m[r][c], 1e-4) << r << "," << c;
    nifti_image_free(nim);
    EXPECT_THROW(write_nifti(Volume(g, SampleType::uint8), dir + "/v.hdr"), InputError);
}

// The SIMD test for NaN and infinity, on every instruction set this CPU has: each kind of
// non-finite value is found at every offset of runs of every length up to a few vectors (the
// unrolled body, the single-vector loop and the scalar tail), and no finite value is taken for
// one (the largest, the subnormals, negative zero).
TEST(FiniteScan, EveryInstructionSetFindsEveryNonFiniteAtEveryOffset) {
    const std::vector<std::string> isas = simd_targets_available();
    ASSERT_FALSE(isas.empty());
    EXPECT_EQ(simd_target(), isas.front());
    auto check = [](auto zero) {
        using T = decltype(zero);
        using L = std::numeric_limits<T>;
        const T finite[] = {L::max(), L::lowest(), L::denorm_min(), -L::denorm_min(), T(-0.0),
                            L::min(), T(1)};
        const T bad[] = {L::quiet_NaN(), -L::quiet_NaN(), L::infinity(), -L::infinity(),
                         L::signaling_NaN()};
        std::vector<T> run(80);
        for (std::size_t n = 0; n <= run.size(); ++n) {
            for (std::size_t i = 0; i < n; ++i) run[i] = finite[i % 7];
            ASSERT_FALSE(any_non_finite(run.data(), n)) << n;
            for (std::size_t at = 0; at < n; ++at) {
                const T keep = run[at];
                run[at] = bad[(at + n) % 5];
                ASSERT_TRUE(any_non_finite(run.data(), n)) << n << " " << at;
                run[at] = keep;
            }
        }
    };
    for (const std::string& isa : isas) {
        SCOPED_TRACE(isa);
        limit_simd(isa);
        EXPECT_EQ(simd_target(), isa);
        check(0.0f);
        check(0.0);
    }
    limit_simd("best");
    EXPECT_EQ(simd_target(), isas.front());
    EXPECT_THROW(limit_simd("avx9"), UsageError);
}

// A raw file is tested chunk by chunk as it is read (either byte order): a clean file is marked
// finite, so the policy has nothing to scan; a NaN anywhere — the last sample of a chunk, the
// very last sample — is still refused with its voxel named, or replaced on request.
TEST(NanPolicy, RawFilesAreTestedAsTheyAreRead) {
    const std::string dir = test::scratch_dir("nan_read");
    Grid g;
    g.dims = ivec3(256, 256, 20);  // 5 MiB of float32: three chunks of 2 MiB, the last partial
    for (const bool big : {false, true}) {
        SCOPED_TRACE(big ? "big endian" : "little endian");
        Volume v(g, SampleType::float32);
        for (int k = 0; k < 20; ++k)
            for (int j = 0; j < 256; ++j)
                for (int i = 0; i < 256; ++i) v.set_value(i, j, k, std::sin(0.01 * (i + j * k)));
        const std::string path = dir + (big ? "/big.nrrd" : "/little.nrrd");
        write_nrrd(v, path, {false, big});
        const Volume clean = load_volume(path);
        EXPECT_TRUE(clean.known_finite);
        EXPECT_EQ(clean.value(5, 6, 7), v.value(5, 6, 7));
        for (const std::uint64_t at : {std::uint64_t(524287), std::uint64_t(1310719)}) {
            Volume bad = v.share();  // the same samples: put back after
            const int i = int(at % 256), j = int(at / 256 % 256), k = int(at / 65536);
            const double keep = bad.value(i, j, k);
            bad.set_value(i, j, k, std::numeric_limits<double>::quiet_NaN());
            write_nrrd(bad, path, {false, big});
            bad.set_value(i, j, k, keep);
            try {
                (void)load_volume(path);
                ADD_FAILURE() << "expected an error";
            } catch (const InputError& e) {
                const std::string m = e.what();
                EXPECT_NE(m.find("1 samples are NaN"), std::string::npos) << m;
                const std::string voxel =
                    std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(k);
                EXPECT_NE(m.find("voxel " + voxel), std::string::npos) << m;
            }
            LoadOptions replace;
            replace.nan = {true, -2.0};
            const Volume fixed = load_volume(path, replace);
            EXPECT_EQ(fixed.value(i, j, k), -2.0);
            EXPECT_FALSE(fixed.known_finite);
        }
    }
}

}  // namespace
}  // namespace isoink
