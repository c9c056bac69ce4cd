// The batch's job lists: a JSON Lines manifest, or --grid overrides of one scene with an output
// pattern. The first byte chooses which; the rest is the manifest, or the pattern and up to four
// --grid values, one a line. Either list is refused (InputError naming the line, UsageError
// naming the flag) or its jobs check, and their documents — the scene with each job's overrides
// — are built and parsed as the batch would before rendering.
#include "batch/batch_jobs.h"
#include "core/error.h"
#include "fuzz_input.h"
#include "scene/scene.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace isoink;
namespace fs = std::filesystem;

namespace {

// A folder with the scene the jobs name ("a.json"), made once per process.
const std::string& folder() {
    static const std::string dir = [] {
        const std::string d = fs::path(fuzz::write_input(nullptr, 0, "_batch")).string() + ".d";
        fs::create_directories(d);
        std::ofstream(d + "/a.json") << R"({
          "volumes": { "s": { "phantom": "sphere", "size": 12, "extent_mm": 12, "radius_mm": 4 } },
          "surfaces": [ { "volume": "s", "isovalue": 0.0 } ],
          "lines": { "suggestive": true },
          "image": { "width": 16, "height": 16 },
          "output": "a.png"
        })";
        return d;
    }();
    return dir;
}

void check_documents(const std::vector<BatchJob>& jobs) {
    check_jobs(jobs);
    for (std::size_t i = 0; i < jobs.size() && i < 8; ++i) {
        try {
            const json doc = job_document(jobs[i]);
            (void)parse_scene(doc, jobs[i].scene, folder());
        } catch (const InputError&) {
        } catch (const UsageError&) {
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::limit_memory();
    if (size == 0) return 0;
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    try {
        if (data[0] % 2 == 0) {
            const std::string manifest = folder() + "/jobs.jsonl";
            std::ofstream(manifest, std::ios::binary | std::ios::trunc) << text;
            check_documents(read_manifest(manifest));
        } else {
            std::vector<std::string> lines;
            std::stringstream ss(text);
            for (std::string l; std::getline(ss, l) && lines.size() < 5;) lines.push_back(l);
            if (lines.empty()) return 0;
            const std::vector<std::string> grids(lines.begin() + 1, lines.end());
            check_documents(grid_jobs(folder() + "/a.json", grids, folder() + "/" + lines[0]));
        }
    } catch (const InputError&) {
    } catch (const UsageError&) {
    }
    return 0;
}
