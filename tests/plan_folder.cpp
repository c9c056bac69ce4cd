#include "plan_folder.h"

#include "test_util.h"

#include <cmath>
#include <sstream>

namespace isoink::test {

const DicomGrid grid{ivec3(40, 36, 24), vec3(2.5, 2.5, 3.0), vec3(-50.0, -45.0, -36.0)};
const char* frame = "1.2.826.0.1.3680043.2.1143.777.1";
const char* other_frame = "1.2.826.0.1.3680043.2.1143.777.9";

double body_hu(const vec3& p) { return glm::length(p / vec3(40, 34, 80)) < 1.0 ? 30.0 : -1000.0; }
double dose_gy(const vec3& p) { return 50.0 * std::exp(-glm::dot(p, p) / (2.0 * 14.0 * 14.0)); }

TestRoi ptv() {
    return {"PTV", "PTV", {230, 30, 30}, true, circle_stack(vec3(0.0), 9.0, -15, 3.0, 11)};
}
TestRoi organ() {
    return {
        "Bladder", "ORGAN", {240, 200, 40}, true, circle_stack(vec3(0, -14, 6), 7.0, -15, 3.0, 11)};
}

std::string scrambled(int k) {
    std::ostringstream s;
    s << std::hex << (0x9e3779b9u * unsigned(k + 7)) << ".dcm";
    return s.str();
}

std::string export_folder(double prescription, double dose_scale) {
    const std::string d = scratch_dir("export");
    DicomRefs ct_a{"", "1.2.826.0.1.3680043.2.1143.777.100", frame, "", ""};
    DicomRefs ct_b{"", "1.2.826.0.1.3680043.2.1143.777.200", frame, "", ""};
    write_ct_series(d + "/images", grid, body_hu, "HFS", ct_a, scrambled);
    write_ct_series(d + "/images", grid, body_hu, "HFS", ct_b,
                    [](int k) { return scrambled(1000 + k); });
    const std::string plan = "1.2.826.0.1.3680043.2.1143.777.300";
    const std::string rs1 = "1.2.826.0.1.3680043.2.1143.777.401";
    write_rt_dose(d + "/" + scrambled(5000), grid,
                  [&](const vec3& p) { return dose_scale * dose_gy(p); }, 0.001,
                  {"", "", frame, plan, ""});
    write_rt_plan(d + "/" + scrambled(5001), prescription, vec3(1.0, -2.0, 0.5),
                  {plan, "", frame, rs1, ""});
    write_structure_set(d + "/" + scrambled(5002), {ptv(), organ()},
                        {rs1, "", frame, "", ct_a.series});
    write_structure_set(d + "/" + scrambled(5003), {organ()},
                        {"1.2.826.0.1.3680043.2.1143.777.402", "", frame, "", ct_b.series});
    return d;
}

}  // namespace isoink::test
