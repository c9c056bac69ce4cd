#include "app/build_textures.h"

#include "core/error.h"
#include "strokes/centres.h"
#include "surface/curvature.h"
#include "surface/marching_cubes.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <set>

namespace isoink {
namespace {

// Gradients shorter than a millionth of the data range per voxel count as zero (plateaus).
double gradient_floor(const Volume& v, const Macrocells& blocks) {
    double lo = 1e300, hi = -1e300;
    const ivec3 nb = blocks.blocks();
    for (int z = 0; z < nb.z; ++z)
        for (int y = 0; y < nb.y; ++y)
            for (int x = 0; x < nb.x; ++x) {
                lo = std::min(lo, blocks.lo(ivec3(x, y, z)));
                hi = std::max(hi, blocks.hi(ivec3(x, y, z)));
            }
    const vec3 s = v.grid().spacing;
    return hi > lo ? 1e-6 * (hi - lo) / std::max({s.x, s.y, s.z}) : 1e-300;
}

const char* reused_reason = "inputs unchanged: products of an earlier frame or view";

// What this frame must compute for each surface (the rest comes from the cache).
struct Work {
    std::vector<bool> texture, centres, curvature;
    bool any(const std::vector<bool>& v) const {
        return std::find(v.begin(), v.end(), true) != v.end();
    }
};

Work work_of(const FramePlan& plan, const TextureCache& cache) {
    const std::size_t n = plan.surfaces.size();
    Work w{std::vector<bool>(n), std::vector<bool>(n), std::vector<bool>(n)};
    for (std::size_t i = 0; i < n; ++i) {
        const PlannedSurface& s = plan.surfaces[i];
        const TextureNeeds& needs = s.texture->needs;
        w.texture[i] = s.texture->marks() && !cache.textures.count(s.texture_key);
        w.curvature[i] = w.texture[i] && needs.curvature && !cache.curvature.count(s.curvature_key);
        w.centres[i] = w.texture[i] && needs.centres && !cache.centres.count(s.centres_key);
    }
    return w;
}

void centres_stages(const FramePlan& plan, const std::vector<SurfaceLayer>& layers,
                    const Work& work, TextureCache& cache, Report& report) {
    const PlannedStage& mc = plan.stage("marching_cubes");
    if (!mc.runs) {
        report.skip_stage("marching_cubes", mc.reason);
        report.skip_stage("centres", plan.stage("centres").reason);
        return;
    }
    if (!work.any(work.centres)) {
        report.reuse_stage("marching_cubes", reused_reason);
        report.reuse_stage("centres", reused_reason);
        return;
    }
    const std::size_t n = plan.surfaces.size();
    report.begin_stage("marching_cubes");
    std::vector<std::vector<vec3>> candidates(n);
    std::uint64_t triangles = 0, active = 0, total = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!work.centres[i]) continue;
        MarchingCubesCounters c;
        const TriangleMesh mesh =
            marching_cubes(*layers[i].volume, *layers[i].blocks, layers[i].isovalue, &c);
        triangles += mesh.triangle_count();
        active += c.blocks_active;
        total += c.blocks_total;
        candidates[i] = triangle_centres(mesh);
        ISOINK_CHECK(candidates[i].size() == mesh.triangle_count());
    }
    json& st = report.end_stage();
    st["triangles"] = triangles;
    st["blocks_active"] = active;
    st["blocks_total"] = total;

    report.begin_stage("centres");
    std::uint64_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!work.centres[i]) continue;
        const PlannedSurface& s = plan.surfaces[i];
        auto centres = std::make_shared<const std::vector<vec3>>(
            select_centres(candidates[i], s.params->spacing_mm, s.params->seed));
        count += centres->size();
        cache.centres[s.centres_key] = std::move(centres);
    }
    report.end_stage()["centres"] = count;
}

void curvature_stage(const FramePlan& plan, const std::vector<SurfaceLayer>& layers,
                     const Work& work, TextureCache& cache, Report& report) {
    const PlannedStage& stage = plan.stage("curvature");
    if (!stage.runs) return report.skip_stage("curvature", stage.reason);
    if (!work.any(work.curvature)) return report.reuse_stage("curvature", reused_reason);
    report.begin_stage("curvature");
    std::uint64_t probes = 0;
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i) {
        if (!work.curvature[i]) continue;
        const PlannedSurface& s = plan.surfaces[i];
        const std::vector<vec3>& centres = *cache.centres.at(s.centres_key);
        const FieldProbe probe(*layers[i].volume, s.params->kernel, s.params->prefilter);
        const double floor = gradient_floor(*layers[i].volume, *layers[i].blocks);
        std::vector<Curvature> curvature(centres.size());
        tbb::parallel_for(std::size_t(0), centres.size(), [&](std::size_t k) {
            const Derivatives d = probe.at_world(centres[k]);
            curvature[k] = curvature_from_derivatives(d.gradient, d.hessian, floor);
        });
        ISOINK_CHECK(curvature.size() == centres.size());
        probes += centres.size();
        cache.curvature[s.curvature_key] =
            std::make_shared<const std::vector<Curvature>>(std::move(curvature));
    }
    report.end_stage()["probes"] = probes;
}

// Slab textures build their slabs and BVH in the bvh stage; the others their coverage, untimed
// (a hash grid or a few numbers).
void texture_stage(const FramePlan& plan, const std::vector<SurfaceLayer>& layers, const Work& work,
                   TextureCache& cache, Report& report) {
    const PlannedStage& stage = plan.stage("bvh");
    bool any_slabs = false;
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i)
        any_slabs |= work.texture[i] && plan.surfaces[i].texture->make_slabs;
    if (!stage.runs)
        report.skip_stage("bvh", stage.reason);
    else if (!any_slabs)
        report.reuse_stage("bvh", reused_reason);
    else
        report.begin_stage("bvh");
    std::uint64_t strokes = 0, invalid = 0, umbilic = 0;
    json kmax = json::array();
    const std::vector<vec3> no_centres;
    const std::vector<Curvature> no_curvature;
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i) {
        if (!work.texture[i]) continue;
        const PlannedSurface& s = plan.surfaces[i];
        const TextureKind& kind = *s.texture;
        auto t = std::make_shared<SurfaceTexture>();
        t->kind = &kind;
        t->color = s.texture_color;
        if (kind.needs.centres) t->centres = cache.centres.at(s.centres_key);
        if (kind.needs.curvature) t->curvature = cache.curvature.at(s.curvature_key);
        const TextureInputs inputs{*s.params, *layers[i].volume,
                                   t->centres ? *t->centres : no_centres,
                                   t->curvature ? *t->curvature : no_curvature};
        if (kind.make_slabs) {
            SlabStats st;
            auto slabs = std::make_shared<const Slabs>(kind.make_slabs(inputs, &st));
            t->bvh = std::make_shared<const SlabBvh>(*slabs);
            t->slabs = std::move(slabs);
            strokes += t->slabs->size();
            if (kind.needs.curvature) {
                invalid += st.skipped_invalid;
                umbilic += st.umbilic;
                kmax.push_back({{"surface", i},
                                {"k_max_per_mm", st.k_max},
                                {"mean_length_mm", st.mean_length_mm}});
            }
        } else {
            t->cover = kind.make_coverage(inputs);
        }
        cache.textures[s.texture_key] = std::move(t);
    }
    if (stage.runs && any_slabs) {
        json& st = report.end_stage();
        st["strokes"] = strokes;
        st["skipped_zero_gradient"] = invalid;
        st["umbilics"] = umbilic;
        st["surfaces"] = kmax;
    }
}

}  // namespace

void TextureCache::keep_only(const FramePlan& plan) {
    std::set<std::uint64_t> keys;
    for (const PlannedSurface& s : plan.surfaces)
        keys.insert({s.centres_key, s.curvature_key, s.texture_key});
    auto prune = [&](auto& map) {
        for (auto it = map.begin(); it != map.end();)
            it = keys.count(it->first) ? std::next(it) : map.erase(it);
    };
    prune(centres);
    prune(curvature);
    prune(textures);
}

std::vector<std::shared_ptr<const SurfaceTexture>> build_textures(
    const FramePlan& plan, const std::vector<SurfaceLayer>& layers, TextureCache& cache,
    Report& report) {
    ISOINK_CHECK(layers.size() == plan.surfaces.size());
    const Work work = work_of(plan, cache);
    centres_stages(plan, layers, work, cache, report);
    curvature_stage(plan, layers, work, cache, report);
    texture_stage(plan, layers, work, cache, report);
    std::vector<std::shared_ptr<const SurfaceTexture>> out(plan.surfaces.size());
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i)
        if (plan.surfaces[i].texture->marks())
            out[i] = cache.textures.at(plan.surfaces[i].texture_key);
    return out;
}

}  // namespace isoink
