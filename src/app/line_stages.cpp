#include "app/line_stages.h"

#include "core/error.h"
#include "core/random.h"
#include "lines/brute_force.h"
#include "lines/line_families.h"
#include "lines/seeded_search.h"
#include "lines/visibility.h"
#include "metrics/line_agreement.h"

#include <algorithm>
#include <chrono>

namespace isoink {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The line functions the scene asks for, for one surface (ε scaled by the volume's size).
std::vector<LineFunction> line_functions(const LinesEntry& lines, const SurfaceLayer& layer,
                                         const Camera& camera) {
    std::vector<LineFunction> out;
    if (lines.contours) {
        LineFunction f;
        f.camera = &camera;
        f.radial = lines.style.uses_interior();
        out.push_back(f);
    }
    if (lines.suggestive) {
        LineFunction f;
        f.kind = LineType::suggestive;
        f.camera = &camera;
        const double diagonal = glm::length(layer.volume->grid().world_bounds().extent());
        f.epsilon = lines.suggestive_epsilon / (diagonal * diagonal);
        out.push_back(f);
    }
    if (lines.terminator) {
        LineFunction f;
        f.kind = LineType::terminator;
        f.normal = *lines.terminator;
        out.push_back(f);
    }
    for (std::size_t k = 0; k < lines.planes.size(); ++k) {
        LineFunction f;
        f.kind = LineType::plane;
        f.normal = lines.planes[k].first;
        f.offset_mm = lines.planes[k].second;
        f.plane = int(k);
        out.push_back(f);
    }
    return out;
}

}  // namespace

std::vector<Polyline> run_line_stages(const LinesEntry& le, const FramePlan& plan,
                                      const std::vector<SurfaceLayer>& layers, const Camera& camera,
                                      Report& report, LineSeeds* seeds, LineFrameStats* stats) {
    std::vector<Polyline> lines;
    if (!plan.runs("lines")) {
        for (const char* s : {"lines", "lines_reference", "visibility"})
            report.skip_stage(s, plan.stage(s).reason);
        return lines;
    }
    const std::uint64_t frame = std::uint64_t(plan.frame);
    LineFrameStats fs;
    report.begin_stage("lines");
    const auto t0 = std::chrono::steady_clock::now();
    LineCounters total;
    std::uint64_t seeded_runs = 0, brute_runs = 0;
    // Kept for the reference pass: which searches were seeded, and what they found.
    struct Run {
        int surface;
        LineFunction fn;
        std::vector<LineSegment> found;
        bool seeded;
    };
    std::vector<Run> runs;
    LineSeeds next;
    for (int i : plan.line_surfaces) {
        const SurfaceLayer& layer = layers[std::size_t(i)];
        const std::vector<LineFunction> functions = line_functions(le, layer, camera);
        for (std::size_t k = 0; k < functions.size(); ++k) {
            const LineFunction& fn = functions[k];
            const auto key = std::make_pair(i, int(k));
            const std::vector<std::uint64_t>* previous = nullptr;
            if (seeds && seeds->cells.count(key)) previous = &seeds->cells.at(key);
            // Cutting planes are cheap by brute force: only the blocks the plane crosses are
            // examined.
            const bool use_seeds = line_family(fn.kind).seedable &&
                                   (le.seeding == LineSeeding::seeded ||
                                    (le.seeding == LineSeeding::automatic && previous));
            LineCounters c;
            std::vector<LineSegment> segs;
            if (use_seeds) {
                SeedingOptions o;
                o.previous_cells = previous;
                const ivec3 d = layer.volume->dims();
                o.probes = le.probes.value_or(std::max({d.x, d.y, d.z}));
                o.seed = hash64(frame * 0x100000001B3ull + std::uint64_t(i) * 7919 + k);
                segs =
                    find_segments_seeded(*layer.volume, *layer.blocks, layer.isovalue, fn, o, &c);
                ++seeded_runs;
            } else {
                segs = find_segments_brute(*layer.volume, *layer.blocks, layer.isovalue, fn, &c);
                ++brute_runs;
            }
            if (seeds) next.cells[key] = segment_cells(segs);
            std::vector<Polyline> l = make_polylines(segs, fn, &c);
            total.cells_visited += c.cells_visited;
            total.segments += c.segments;
            total.open_ends += c.open_ends;
            total.seed_cells += c.seed_cells;
            total.probes += c.probes;
            total.probe_hits += c.probe_hits;
            for (Polyline& p : l) {
                p.surface = i;
                lines.push_back(std::move(p));
            }
            if (le.recall) runs.push_back(Run{i, fn, std::move(segs), use_seeds});
        }
    }
    fs.lines_seconds = seconds_since(t0);
    fs.segments = total.segments;
    json& st = report.end_stage();
    st["seeding"] = seeded_runs && brute_runs ? "mixed" : seeded_runs ? "seeded" : "brute force";
    st["cells_visited"] = total.cells_visited;
    st["segments"] = total.segments;
    st["polylines"] = lines.size();
    st["open_ends"] = total.open_ends;
    if (seeded_runs) {
        st["seed_cells"] = total.seed_cells;
        st["probes"] = total.probes;
        st["probe_hits"] = total.probe_hits;
    }
    if (seeds) seeds->cells = std::move(next.cells);

    // The reference: brute force for every seeded search (a brute-force search is its own).
    if (!plan.runs("lines_reference")) {
        report.skip_stage("lines_reference", plan.stage("lines_reference").reason);
    } else {
        report.begin_stage("lines_reference");
        const auto r0 = std::chrono::steady_clock::now();
        LineAgreement agreement;
        std::uint64_t reference_segments = 0;
        for (const Run& run : runs) {
            const SurfaceLayer& layer = layers[std::size_t(run.surface)];
            if (!run.seeded) {
                // A brute-force search is its own reference.
                agreement.add(compare_lines(run.found, run.found));
                reference_segments += run.found.size();
                continue;
            }
            const std::vector<LineSegment> ref =
                find_segments_brute(*layer.volume, *layer.blocks, layer.isovalue, run.fn);
            agreement.add(compare_lines(run.found, ref));
            reference_segments += ref.size();
        }
        fs.reference = true;
        fs.reference_segments = reference_segments;
        fs.agreement = agreement;
        fs.reference_seconds = seconds_since(r0);
        json& rs = report.end_stage();
        rs["reference_segments"] = reference_segments;
        rs["reference_vertices"] = agreement.reference;
        rs["matched_vertices"] = agreement.matched;
        rs["recall"] = agreement.recall();
        rs["precision"] = agreement.precision();
    }
    if (stats) *stats = fs;

    if (!plan.runs("visibility")) {
        report.skip_stage("visibility", plan.stage("visibility").reason);
        return lines;
    }
    report.begin_stage("visibility");
    std::vector<Occluder> occluders;
    double offset = le.depth_offset_mm;
    for (std::size_t i = 0; i < layers.size(); ++i) {
        const SurfaceLayer& l = layers[i];
        occluders.push_back(Occluder{l.volume, l.blocks, l.isovalue, l.opacity >= 1.0, int(i)});
        if (le.depth_offset_mm < 0) {
            const double diag = glm::length(l.volume->grid().spacing);
            offset = offset < 0 ? diag : std::max(offset, diag);
        }
    }
    VisibilityCounters vc;
    compute_visibility(lines, occluders, camera, le.visibility_stride, offset, &vc);
    for (const Polyline& l : lines) ISOINK_CHECK(l.visible.size() == l.points.size());
    json& vs = report.end_stage();
    vs["vertices"] = vc.vertices;
    vs["tested"] = vc.tested;
    vs["hidden"] = vc.hidden;
    vs["stride"] = le.visibility_stride;
    vs["depth_offset_mm"] = offset;
    return lines;
}

}  // namespace isoink
