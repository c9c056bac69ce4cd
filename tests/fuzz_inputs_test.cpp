// Every input a fuzzer found crashing (kept in tests/fuzz_inputs/<target>/ after the fix) goes
// through the same reader again: it must load or be refused with an InputError, and under the
// sanitizer build (.ci/run's second half) without any sanitizer report.
#include "core/error.h"
#include "dicom/dicom_rt.h"
#include "scene/scene.h"
#include "test_util.h"
#include "volume/load_volume.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace isoink {
namespace {
namespace fs = std::filesystem;

// Copies the input under the extension its reader expects (as the fuzz target does) and reads it.
void read_as(const std::string& target, const fs::path& input, const std::string& dir) {
    static const std::map<std::string, std::string> ext = {
        {"nrrd", ".nrrd"},      {"metaimage", ".mha"},       {"nifti", ".nii"},
        {"dicom_dose", ".dcm"}, {"dicom_structure", ".dcm"}, {"scene", ".json"}};
    const std::string path = dir + "/input" + ext.at(target);
    fs::copy_file(input, path, fs::copy_options::overwrite_existing);
    if (target == "dicom_dose") {
        read_rt_dose(path);
    } else if (target == "dicom_structure") {
        read_structure_set(path);
    } else if (target == "scene") {
        parse_scene(read_scene_json(path), path, dir);
    } else {
        load_volume(path);
    }
}

TEST(FuzzInputs, EveryKeptInputIsReadOrRefusedCleanly) {
    const fs::path root = fs::path(ISOINK_SOURCE_DIR) / "tests" / "fuzz_inputs";
    const std::string dir = test::scratch_dir("fuzz_inputs");
    int count = 0;
    for (const auto& target : fs::directory_iterator(root)) {
        if (!target.is_directory()) continue;
        for (const auto& input : fs::directory_iterator(target.path())) {
            ++count;
            try {
                read_as(target.path().filename().string(), input.path(), dir);
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find("input"), std::string::npos)
                    << e.what();  // names the file
            }
        }
    }
    EXPECT_GT(count, 0);
    std::printf("%d kept fuzz inputs read or refused\n", count);
}

}  // namespace
}  // namespace isoink
