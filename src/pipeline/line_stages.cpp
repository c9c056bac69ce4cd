#include "pipeline/line_stages.h"

#include "core/error.h"
#include "core/random.h"
#include "lines/brute_force.h"
#include "lines/cell_lines.h"
#include "lines/hysteresis.h"
#include "lines/line_families.h"
#include "lines/line_field.h"
#include "lines/seeded_search.h"
#include "lines/surface_scale.h"
#include "lines/visibility.h"
#include "metrics/line_agreement.h"
#include "metrics/line_drawing_metrics.h"

#include <algorithm>
#include <chrono>
#include <memory>

namespace isoink {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The lattice nodes of the blocks that span the isovalue (lo > hi when none does).
void active_nodes(const Volume& v, const Macrocells& blocks, double iso, ivec3& lo, ivec3& hi) {
    lo = v.dims();
    hi = ivec3(-1);
    for (const ivec3& b : blocks.spanning(iso)) {
        lo = glm::min(lo, b * Macrocells::block_cells);
        hi = glm::max(hi, (b + 1) * Macrocells::block_cells);
    }
    hi = glm::min(hi, v.dims() - 1);
}

}  // namespace

// What a surface's line functions share whatever the view: the smooth reconstruction and the
// surface's scale.
struct SurfaceLineSetup {
    int surface = -1;
    std::unique_ptr<LineField> field;
    SurfaceScale scale;
};

namespace {

using SurfaceLines = SurfaceLineSetup;

std::shared_ptr<const SurfaceLines> surface_lines(const LinesEntry& le, int i,
                                                  const SurfaceLayer& layer) {
    auto made = std::make_shared<SurfaceLines>();
    SurfaceLines& out = *made;
    out.surface = i;
    if (le.reconstruction.kernel == LineKernel::bspline3) {
        ivec3 lo, hi;
        active_nodes(*layer.volume, *layer.blocks, layer.isovalue, lo, hi);
        // The scale smooths only what the functions read of the smoothed field.
        LineReconstruction r = le.reconstruction;
        if (!line_setup_smooths(le)) r.scale_mm = 0.0;
        if (hi.x >= lo.x) out.field = std::make_unique<LineField>(*layer.volume, r, lo, hi);
    }
    if (line_setup_scales(le)) {
        LineFunction probe;
        probe.kind = LineType::suggestive;  // reads the Hessian
        probe.field = out.field.get();
        const CellLines cells(*layer.volume, layer.isovalue, probe);
        out.scale = surface_scale(cells, *layer.blocks, layer.isovalue, 4096,
                                  hash64(0x5CA1Eull + std::uint64_t(i)));
    }
    return made;
}

// The line functions the scene asks for, for one surface: its families' table rows make them.
std::vector<LineFunction> line_functions(const LinesEntry& lines, const SurfaceLayer& layer,
                                         const SurfaceLines& sl, const Camera& camera) {
    LineFamilyContext c;
    c.camera = &camera;
    c.interior = lines.style.uses_interior();
    c.curvedness = sl.scale.curvedness;
    c.diagonal_mm = glm::length(layer.volume->grid().world_bounds().extent());
    std::vector<LineFunction> out = isoink::line_functions(lines.families, c);
    for (LineFunction& f : out) f.field = sl.field.get();
    return out;
}

// Kept for the reference pass: which searches were seeded, and what they found.
struct Run {
    int surface;
    LineFunction fn;
    std::vector<LineSegment> found;
    bool seeded;
};

struct Extraction {
    std::vector<Polyline> lines;
    LineCounters total;
    HysteresisCounters hysteresis;
    std::uint64_t seeded_runs = 0, brute_runs = 0;
    std::vector<Run> runs;
    LineSeeds next;
};

// Every line surface's lines for one camera: searched (seeded or brute force), chained, made
// relative to the surface's scale and passed through hysteresis.
Extraction extract(const LinesEntry& le, const FramePlan& plan,
                   const std::vector<SurfaceLayer>& layers,
                   const std::vector<std::shared_ptr<const SurfaceLines>>& sls,
                   const Camera& camera, const LineSeeds* seeds, bool keep_runs,
                   const CancelToken* cancel) {
    Extraction e;
    const std::uint64_t frame = std::uint64_t(plan.frame);
    Hysteresis h = le.hysteresis;
    if (le.families.suggestive_epsilon) h.suggestive.low = 0.0;  // the absolute test has decided
    for (const auto& setup : sls) {
        const SurfaceLines& sl = *setup;
        const int i = sl.surface;
        const SurfaceLayer& layer = layers[std::size_t(i)];
        const std::vector<LineFunction> functions = line_functions(le, layer, sl, camera);
        std::vector<Polyline> surface_lines;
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
                o.cancel = cancel;
                segs =
                    find_segments_seeded(*layer.volume, *layer.blocks, layer.isovalue, fn, o, &c);
                ++e.seeded_runs;
            } else {
                segs = find_segments_brute(*layer.volume, *layer.blocks, layer.isovalue, fn, &c,
                                           cancel);
                ++e.brute_runs;
            }
            e.next.cells[key] = segment_cells(segs);
            std::vector<Polyline> l = make_polylines(segs, fn, &c);
            e.total.cells_visited += c.cells_visited;
            e.total.segments += c.segments;
            e.total.open_ends += c.open_ends;
            e.total.seed_cells += c.seed_cells;
            e.total.probes += c.probes;
            e.total.probe_hits += c.probe_hits;
            for (Polyline& p : l) {
                p.surface = i;
                surface_lines.push_back(std::move(p));
            }
            if (keep_runs) e.runs.push_back(Run{i, fn, std::move(segs), use_seeds});
        }
        relative_strength(surface_lines, sl.scale.curvedness);
        HysteresisCounters hc;
        surface_lines = apply_hysteresis(std::move(surface_lines), h, camera, &hc);
        e.hysteresis.runs += hc.runs;
        e.hysteresis.runs_kept += hc.runs_kept;
        for (Polyline& p : surface_lines) e.lines.push_back(std::move(p));
    }
    return e;
}

std::vector<Occluder> occluders_of(const std::vector<SurfaceLayer>& layers, const LinesEntry& le,
                                   double& offset) {
    std::vector<Occluder> occluders;
    offset = le.depth_offset_mm;
    for (std::size_t i = 0; i < layers.size(); ++i) {
        const SurfaceLayer& l = layers[i];
        occluders.push_back(Occluder{l.volume, l.blocks, l.isovalue, l.opacity >= 1.0, int(i)});
        if (le.depth_offset_mm < 0) {
            const double diag = glm::length(l.volume->grid().spacing);
            offset = offset < 0 ? diag : std::max(offset, diag);
        }
    }
    return occluders;
}

// The camera turned by `degrees` about its target, around its up vector.
Camera turned(const Camera& camera, double degrees) {
    CameraSpec s = camera.spec();
    const double a = glm::radians(degrees);
    const vec3 axis = glm::normalize(s.up);
    const vec3 d = s.eye - s.target;
    const vec3 rotated = d * std::cos(a) + glm::cross(axis, d) * std::sin(a) +
                         axis * glm::dot(axis, d) * (1.0 - std::cos(a));
    s.eye = s.target + rotated;
    return Camera(s, camera.width(), camera.height());
}

}  // namespace

std::uint64_t setup_bytes(const SurfaceLineSetup& setup) {
    return setup.field ? setup.field->smoothed_bytes() : 0;
}

std::vector<Polyline> run_line_stages(const LinesEntry& le, const FramePlan& plan,
                                      const std::vector<SurfaceLayer>& layers, const Camera& camera,
                                      Report& report, LineSeeds* seeds, LineFrameStats* stats,
                                      LineSetupCache* shared, const CancelToken* cancel) {
    std::vector<Polyline> lines;
    if (!plan.runs("lines")) {
        for (const char* s : {"lines", "lines_reference", "visibility", "line_coherence"})
            report.skip_stage(s, plan.stage(s).reason);
        return lines;
    }
    LineFrameStats fs;
    report.begin_stage("lines");
    const auto t0 = std::chrono::steady_clock::now();
    // A surface's setup is reused from the previous frame while its isovalue is unchanged, and
    // in a batch from any earlier job with the same key.
    std::vector<std::shared_ptr<const SurfaceLines>> sls;
    std::map<std::uint64_t, std::shared_ptr<const SurfaceLineSetup>> setups;
    std::uint64_t reused = 0;
    auto find = [](const std::map<std::uint64_t, std::shared_ptr<const SurfaceLineSetup>>& m,
                   std::uint64_t key) {
        const auto it = m.find(key);
        return it != m.end() ? it->second : nullptr;
    };
    for (int i : plan.line_surfaces) {
        const std::uint64_t key = plan.surfaces[std::size_t(i)].lines_key;
        std::shared_ptr<const SurfaceLineSetup> setup;
        if (seeds) setup = find(seeds->setups, key);
        if (!setup && shared) setup = find(shared->setups, key);
        if (setup)
            ++reused;
        else
            setup = surface_lines(le, i, layers[std::size_t(i)]);
        check_cancel(cancel);
        if (shared) shared->setups[key] = setup;
        sls.push_back(setup);
        setups[key] = setup;
    }
    if (seeds) seeds->setups = std::move(setups);
    const double setup_seconds = seconds_since(t0);
    Extraction ex = extract(le, plan, layers, sls, camera, seeds, le.recall, cancel);
    lines = std::move(ex.lines);
    const LineCounters& total = ex.total;
    fs.lines_seconds = seconds_since(t0);
    fs.segments = total.segments;
    json& st = report.end_stage();
    st["seeding"] = ex.seeded_runs && ex.brute_runs ? "mixed"
                    : ex.seeded_runs                ? "seeded"
                                                    : "brute force";
    st["kernel"] = line_kernel_name(le.reconstruction.kernel);
    std::uint64_t smoothed = 0;
    double smoothing = 0.0;
    json scales = json::array();
    for (const auto& setup : sls) {
        const SurfaceLines& sl = *setup;
        if (sl.field) {
            smoothed += sl.field->smoothed_bytes();
            smoothing += sl.field->smoothing_seconds();
        }
        scales.push_back(
            {{"surface", sl.surface},
             {"scale_mm",
              {sl.field ? sl.field->scale_mm().x : 0.0, sl.field ? sl.field->scale_mm().y : 0.0,
               sl.field ? sl.field->scale_mm().z : 0.0}},
             {"curvedness_per_mm", sl.scale.curvedness},
             {"samples", sl.scale.samples},
             {"fallback", sl.scale.fallback}});
    }
    st["surface_scale"] = scales;
    st["smoothed_bytes"] = smoothed;
    st["smoothing_seconds"] = smoothing;
    st["setup_seconds"] = setup_seconds;
    st["setups_reused"] = reused;
    st["cells_visited"] = total.cells_visited;
    st["segments"] = total.segments;
    st["polylines"] = lines.size();
    st["open_ends"] = total.open_ends;
    st["hysteresis_runs"] = ex.hysteresis.runs;
    st["hysteresis_runs_kept"] = ex.hysteresis.runs_kept;
    if (ex.seeded_runs) {
        st["seed_cells"] = total.seed_cells;
        st["probes"] = total.probes;
        st["probe_hits"] = total.probe_hits;
    }
    if (seeds) seeds->cells = std::move(ex.next.cells);
    std::vector<Run>& runs = ex.runs;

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
            const std::vector<LineSegment> ref = find_segments_brute(
                *layer.volume, *layer.blocks, layer.isovalue, run.fn, nullptr, cancel);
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

    const bool visibility = plan.runs("visibility");
    double offset = 0.0;
    const std::vector<Occluder> occluders = occluders_of(layers, le, offset);
    if (!visibility) {
        report.skip_stage("visibility", plan.stage("visibility").reason);
    } else {
        report.begin_stage("visibility");
        VisibilityCounters vc;
        check_cancel(cancel);
        compute_visibility(lines, occluders, camera, le.visibility_stride, offset, &vc, cancel);
        for (const Polyline& l : lines) ISOINK_CHECK(l.visible.size() == l.points.size());
        json& vs = report.end_stage();
        vs["vertices"] = vc.vertices;
        vs["tested"] = vc.tested;
        vs["hidden"] = vc.hidden;
        vs["stride"] = le.visibility_stride;
        vs["depth_offset_mm"] = offset;
    }

    // Coherence: the same lines for the camera turned by 1°, compared in object space.
    if (!plan.runs("line_coherence")) {
        report.skip_stage("line_coherence", plan.stage("line_coherence").reason);
        return lines;
    }
    report.begin_stage("line_coherence");
    const Camera other = turned(camera, 1.0);
    Extraction ox = extract(le, plan, layers, sls, other, nullptr, false, cancel);
    if (visibility)
        compute_visibility(ox.lines, occluders, other, le.visibility_stride, offset, nullptr,
                           cancel);
    double voxel = 0.0;
    std::vector<vec3> surface_points;
    for (const auto& setup : sls) {
        const SurfaceLines& sl = *setup;
        const Volume& v = *layers[std::size_t(sl.surface)].volume;
        const vec3 h = v.grid().spacing;
        voxel = std::max(voxel, std::min({h.x, h.y, h.z}));
        surface_points.insert(surface_points.end(), sl.scale.points.begin(), sl.scale.points.end());
    }
    const Coherence c =
        coherence(drawn_segments(lines, le.style, camera),
                  drawn_segments(ox.lines, le.style, other), surface_points, 0.5 * voxel);
    fs.coherence = c;
    json& cs = report.end_stage();
    cs["turn_deg"] = 1.0;
    cs["radius_mm"] = c.radius_mm;
    cs["coherence"] = c.share;
    cs["chance"] = c.chance;
    cs["vertices"] = c.vertices;
    if (stats) *stats = fs;
    return lines;
}

}  // namespace isoink
