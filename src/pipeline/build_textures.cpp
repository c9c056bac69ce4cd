#include "pipeline/build_textures.h"

#include "core/error.h"
#include "core/stage_key.h"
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

// After the centres stage: the carry's measures for this frame and its new state.
void note_carry(const FramePlan& plan, const TextureCache& cache, StrokeCarry& carry) {
    carry.frame.assign(plan.surfaces.size(), std::nullopt);
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i) {
        const PlannedSurface& s = plan.surfaces[i];
        StrokeCarry::Surface& c = carry.surfaces[i];
        if (!s.centres_key || !s.texture->marks()) continue;
        const auto now = cache.centres.at(s.centres_key);
        if (!c.moves) {
            // The first frame, or nothing moved: every centre stays where it was.
            carry.frame[i] = CentreCarry{now->size(), c.centres ? now->size() : 0,
                                         c.centres ? 0 : now->size(), 0, 0.0};
        } else if (!carry.carry) {
            carry.frame[i] = match_centres(*c.centres, *now, carry.mm_per_pixel);
        }  // carried: measured when they were made
        c.still_key = c.next_still_key;
        c.chain_key = s.centres_key;
        c.centres = now;
        const auto ids = cache.centre_ids.find(s.centres_key);
        c.ids = ids != cache.centre_ids.end() ? ids->second : nullptr;
    }
}

void centres_stages(const FramePlan& plan, const std::vector<SurfaceLayer>& layers,
                    const Work& work, TextureCache& cache, Report& report, StrokeCarry* carry,
                    const CancelToken* cancel) {
    const PlannedStage& mc = plan.stage("marching_cubes");
    if (carry) carry->frame.assign(plan.surfaces.size(), std::nullopt);
    if (!mc.runs) {
        report.skip_stage("marching_cubes", mc.reason);
        report.skip_stage("centres", plan.stage("centres").reason);
        return;
    }
    std::vector<std::optional<CentreCarry>> carried(plan.surfaces.size());
    if (!work.any(work.centres)) {
        report.reuse_stage("marching_cubes", reused_reason);
        report.reuse_stage("centres", reused_reason);
        if (carry) note_carry(plan, cache, *carry);
        return;
    }
    const std::size_t n = plan.surfaces.size();
    report.begin_stage("marching_cubes");
    std::vector<std::vector<vec3>> candidates(n);
    std::uint64_t triangles = 0, active = 0, total = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!work.centres[i]) continue;
        MarchingCubesCounters c;
        const TriangleMesh mesh = marching_cubes(*layers[i].volume, *layers[i].blocks,
                                                 layers[i].isovalue, &c, false, cancel);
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

    check_cancel(cancel);
    report.begin_stage("centres");
    std::uint64_t count = 0, moved = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!work.centres[i]) continue;
        const PlannedSurface& s = plan.surfaces[i];
        std::shared_ptr<const std::vector<vec3>> centres;
        if (carry && carry->carry && carry->surfaces[i].moves) {
            // Newton steps on the field the raycaster draws (trilinear).
            const FieldProbe probe(*layers[i].volume, Kernel::trilinear);
            CentreCarry c;
            std::vector<std::uint64_t> ids;
            const StrokeCarry::Surface& from = carry->surfaces[i];
            centres = std::make_shared<const std::vector<vec3>>(
                carry_centres(*from.centres, probe, layers[i].isovalue,
                              gradient_floor(*layers[i].volume, *layers[i].blocks), candidates[i],
                              s.params->spacing_mm, s.params->seed, &c, from.ids.get(), &ids));
            cache.centre_ids[s.centres_key] =
                std::make_shared<const std::vector<std::uint64_t>>(std::move(ids));
            carried[i] = c;
            moved += c.persisted;
        } else {
            centres = std::make_shared<const std::vector<vec3>>(select_centres(
                candidates[i], s.params->spacing_mm, s.params->seed, {}, nullptr, cancel));
        }
        count += centres->size();
        cache.centres[s.centres_key] = std::move(centres);
    }
    json& cs = report.end_stage();
    cs["centres"] = count;
    if (carry && carry->carry) cs["carried"] = moved;
    if (!carry) return;
    note_carry(plan, cache, *carry);
    for (std::size_t i = 0; i < n; ++i)
        if (carried[i]) carry->frame[i] = carried[i];
}

void curvature_stage(const FramePlan& plan, const std::vector<SurfaceLayer>& layers,
                     const Work& work, TextureCache& cache, Report& report,
                     const CancelToken* cancel) {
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
            if ((k & 1023) == 0) check_cancel(cancel);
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
        const auto ids = cache.centre_ids.find(s.centres_key);
        const TextureInputs inputs{*s.params, *layers[i].volume,
                                   t->centres ? *t->centres : no_centres,
                                   t->curvature ? *t->curvature : no_curvature,
                                   ids != cache.centre_ids.end() ? ids->second.get() : nullptr};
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
    prune(centre_ids);
    prune(curvature);
    prune(textures);
}

void StrokeCarry::rekey(FramePlan& plan, const std::map<std::string, VolumeFacts>& facts) {
    surfaces.resize(plan.surfaces.size());
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i) {
        PlannedSurface& s = plan.surfaces[i];
        Surface& c = surfaces[i];
        c.next_still_key = s.centres_key;
        c.moves = s.centres_key && c.centres && c.still_key != s.centres_key;
        if (!carry || !s.centres_key || !c.centres) continue;
        // Unchanged inputs keep the centres held; changed ones extend their history.
        rekey_centres(
            s, facts.at(s.volume),
            c.moves ? StageKey().add(c.chain_key).add(s.centres_key).value() : c.chain_key);
    }
}

json StrokeCarry::frame_json() const {
    CentreCarry sum;
    double shift = 0.0;
    for (const auto& f : frame) {
        if (!f) continue;
        sum.count += f->count;
        sum.persisted += f->persisted;
        sum.added += f->added;
        sum.dropped += f->dropped;
        shift += f->mean_shift_mm * double(f->persisted);
    }
    return {{"mode", carry ? "carry" : "reseed"},
            {"count", sum.count},
            {"persisted", sum.persisted},
            {"added", sum.added},
            {"dropped", sum.dropped},
            {"mean_shift_px", sum.persisted ? shift / double(sum.persisted) / mm_per_pixel : 0.0}};
}

std::vector<std::shared_ptr<const SurfaceTexture>> build_textures(
    const FramePlan& plan, const std::vector<SurfaceLayer>& layers, TextureCache& cache,
    Report& report, StrokeCarry* carry, const CancelToken* cancel) {
    ISOINK_CHECK(layers.size() == plan.surfaces.size());
    const Work work = work_of(plan, cache);
    if (carry) ISOINK_CHECK(carry->surfaces.size() == plan.surfaces.size());
    check_cancel(cancel);
    centres_stages(plan, layers, work, cache, report, carry, cancel);
    check_cancel(cancel);
    curvature_stage(plan, layers, work, cache, report, cancel);
    check_cancel(cancel);
    texture_stage(plan, layers, work, cache, report);
    check_cancel(cancel);
    std::vector<std::shared_ptr<const SurfaceTexture>> out(plan.surfaces.size());
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i)
        if (plan.surfaces[i].texture->marks())
            out[i] = cache.textures.at(plan.surfaces[i].texture_key);
    return out;
}

}  // namespace isoink
