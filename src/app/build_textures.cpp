#include "app/build_textures.h"

#include "core/error.h"
#include "strokes/centres.h"
#include "surface/curvature.h"
#include "surface/marching_cubes.h"

#include <tbb/parallel_for.h>

#include <algorithm>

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

}  // namespace

std::vector<std::unique_ptr<SurfaceTexture>> build_textures(const Scene& scene,
                                                            const std::vector<SurfaceLayer>& layers,
                                                            Report& report) {
    const std::size_t n = scene.surfaces.size();
    std::vector<std::unique_ptr<SurfaceTexture>> out(n);
    std::vector<const TextureKind*> kinds(n);
    bool any_mesh = false, any_curvature = false, any_slabs = false;
    for (std::size_t i = 0; i < n; ++i) {
        const TextureEntry& t = scene.surfaces[i].texture;
        kinds[i] = &texture_kind(t.type);
        if (!kinds[i]->marks()) continue;
        out[i] = std::make_unique<SurfaceTexture>();
        out[i]->kind = kinds[i];
        out[i]->color = t.params.color.value_or(0.35 * scene.surfaces[i].color);
        any_mesh |= kinds[i]->needs.mesh;
        any_curvature |= kinds[i]->needs.curvature;
        any_slabs |= kinds[i]->needs.slabs;
    }
    const std::string why = "no surface's texture needs it";

    std::vector<std::vector<vec3>> centres(n);
    if (any_mesh) {
        report.begin_stage("marching_cubes");
        std::vector<std::vector<vec3>> candidates(n);
        std::uint64_t triangles = 0, active = 0, total = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!kinds[i]->needs.mesh) continue;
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
            if (!kinds[i]->needs.centres) continue;
            const TextureParams& t = scene.surfaces[i].texture.params;
            centres[i] = select_centres(candidates[i], t.spacing_mm, t.seed);
            count += centres[i].size();
        }
        report.end_stage()["centres"] = count;
    } else {
        report.skip_stage("marching_cubes", why);
        report.skip_stage("centres", why);
    }

    std::vector<std::vector<Curvature>> curvature(n);
    if (any_curvature) {
        report.begin_stage("curvature");
        std::uint64_t probes = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!kinds[i]->needs.curvature) continue;
            const TextureParams& t = scene.surfaces[i].texture.params;
            const FieldProbe probe(*layers[i].volume, t.kernel, t.prefilter);
            const double floor = gradient_floor(*layers[i].volume, *layers[i].blocks);
            curvature[i].resize(centres[i].size());
            tbb::parallel_for(std::size_t(0), centres[i].size(), [&](std::size_t k) {
                const Derivatives d = probe.at_world(centres[i][k]);
                curvature[i][k] = curvature_from_derivatives(d.gradient, d.hessian, floor);
            });
            probes += centres[i].size();
        }
        report.end_stage()["probes"] = probes;
    } else {
        report.skip_stage("curvature", why);
    }

    // Slab textures build their slabs and BVH here; the others their coverage, untimed (cheap).
    std::uint64_t strokes = 0, invalid = 0, umbilic = 0;
    json kmax = json::array();
    if (any_slabs) report.begin_stage("bvh");
    for (std::size_t i = 0; i < n; ++i) {
        if (!out[i]) continue;
        const TextureInputs inputs{scene.surfaces[i].texture.params, *layers[i].volume, centres[i],
                                   curvature[i]};
        if (kinds[i]->make_slabs) {
            SlabStats st;
            auto slabs = std::make_shared<const Slabs>(kinds[i]->make_slabs(inputs, &st));
            out[i]->bvh = std::make_shared<const SlabBvh>(*slabs);
            out[i]->slabs = std::move(slabs);
            strokes += out[i]->slabs->size();
            if (kinds[i]->needs.curvature) {
                invalid += st.skipped_invalid;
                umbilic += st.umbilic;
                kmax.push_back({{"surface", i},
                                {"k_max_per_mm", st.k_max},
                                {"mean_length_mm", st.mean_length_mm}});
            }
        } else {
            out[i]->cover = kinds[i]->make_coverage(inputs);
        }
        if (kinds[i]->needs.centres)
            out[i]->centres = std::make_shared<const std::vector<vec3>>(std::move(centres[i]));
        if (kinds[i]->needs.curvature)
            out[i]->curvature =
                std::make_shared<const std::vector<Curvature>>(std::move(curvature[i]));
    }
    if (any_slabs) {
        json& st = report.end_stage();
        st["strokes"] = strokes;
        st["skipped_zero_gradient"] = invalid;
        st["umbilics"] = umbilic;
        st["surfaces"] = kmax;
    } else {
        report.skip_stage("bvh", why);
    }
    return out;
}

}  // namespace isoink
