#include "lines/line_families.h"

#include "core/descriptor_table.h"

#include <sstream>

namespace isoink {
namespace {

double contour_g(const LinePoint& x, const LineFunction&) { return glm::dot(x.n, x.v); }
double suggestive_g(const LinePoint& x, const LineFunction&) { return x.s; }
double terminator_g(const LinePoint& x, const LineFunction& f) { return glm::dot(x.n, f.normal); }
double plane_g(const LinePoint& x, const LineFunction& f) {
    return glm::dot(x.p, f.normal) - f.offset_mm;
}

std::vector<LineFamily> make_families() {
    return {
        {LineType::contour, "contour", "contours", "n̂·v", true, true, false, false, true,
         "the visible and hidden strokes of `style`; interior contours (s < 0) by rule", contour_g},
        {LineType::suggestive, "suggestive", "suggestive", "s = κ_r |w|² (radial curvature)", true,
         true, true, true, true, "as contours", suggestive_g},
        {LineType::plane, "plane", "planes", "x·normal − offset", false, false, false, false, false,
         "as contours; `side` rules by the plane's side", plane_g},
        {LineType::terminator, "terminator", "terminator", "n̂·l (l toward the light)", true, false,
         false, false, true, "as contours", terminator_g},
    };
}

}  // namespace

const std::vector<LineFamily>& line_families() {
    static const std::vector<LineFamily> families = checked_table(make_families);
    return families;
}

const LineFamily& line_family(LineType t) { return line_families()[std::size_t(t)]; }

const char* line_type_name(LineType t) { return line_family(t).name; }

const LineFamily* find_line_family(std::string_view name) {
    return find_by_name(line_families(), name);
}

std::string line_family_names() {
    std::string out;
    const auto& f = line_families();
    for (std::size_t i = 0; i < f.size(); ++i)
        out += std::string(i == 0              ? ""
                           : i + 1 == f.size() ? " or "
                                               : ", ") +
               "\"" + f[i].name + "\"";
    return out;
}

std::string line_families_markdown() {
    std::ostringstream md;
    md << "| family | drawn by | g | needs | seeded in animations | default style |\n"
          "|---|---|---|---|---|---|\n";
    for (const LineFamily& f : line_families()) {
        std::string needs;
        const std::pair<bool, const char*> parts[] = {{f.needs_normal, "normal"},
                                                      {f.needs_camera, "view"},
                                                      {f.needs_radial, "radial curvature"},
                                                      {f.derivative_test, "D_w s test"}};
        for (const auto& [on, name] : parts)
            if (on) needs += (needs.empty() ? "" : ", ") + std::string(name);
        md << "| `" << f.name << "` | `lines." << f.enabled << "` | " << markdown_cell(f.g_text)
           << " | " << (needs.empty() ? "position only" : needs) << " | "
           << (f.seedable ? "yes" : "no") << " | " << markdown_cell(f.style) << " |\n";
    }
    return md.str();
}

}  // namespace isoink
