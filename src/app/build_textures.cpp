#include "app/build_textures.h"

#include "strokes/centres.h"
#include "surface/curvature.h"
#include "surface/marching_cubes.h"

#include <tbb/parallel_for.h>

#include <algorithm>

namespace isoink {
namespace {

bool uses_mesh(TextureType t) {
    return t == TextureType::strokes || t == TextureType::random_strokes || t == TextureType::spots;
}
bool uses_slabs(TextureType t) {
    return t == TextureType::strokes || t == TextureType::random_strokes;
}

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
    bool any_mesh = false, any_curvature = false, any_slabs = false;
    for (std::size_t i = 0; i < n; ++i) {
        const TextureEntry& t = scene.surfaces[i].texture;
        if (t.type == TextureType::none) continue;
        out[i] = std::make_unique<SurfaceTexture>();
        out[i]->type = t.type;
        out[i]->color = t.color.value_or(0.35 * scene.surfaces[i].color);
        out[i]->contours = t.contours;
        any_mesh |= uses_mesh(t.type);
        any_curvature |= t.type == TextureType::strokes;
        any_slabs |= uses_slabs(t.type);
    }
    const std::string why = "no surface's texture needs it";

    std::vector<std::vector<vec3>> candidates(n), centres(n);
    if (any_mesh) {
        report.begin_stage("marching_cubes");
        std::uint64_t triangles = 0, active = 0, total = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!out[i] || !uses_mesh(out[i]->type)) continue;
            MarchingCubesCounters c;
            const TriangleMesh mesh =
                marching_cubes(*layers[i].volume, *layers[i].blocks, layers[i].isovalue, &c);
            triangles += mesh.triangle_count();
            active += c.blocks_active;
            total += c.blocks_total;
            candidates[i] = triangle_centres(mesh);
        }
        json& st = report.end_stage();
        st["triangles"] = triangles;
        st["blocks_active"] = active;
        st["blocks_total"] = total;

        report.begin_stage("centres");
        std::uint64_t count = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (candidates[i].empty()) continue;
            const TextureEntry& t = scene.surfaces[i].texture;
            centres[i] = select_centres(candidates[i], t.spacing_mm, t.seed);
            candidates[i] = {};
            count += centres[i].size();
            if (t.type == TextureType::spots)
                out[i]->spots = std::make_unique<SpotGrid>(centres[i], 0.5 * t.radius_mm);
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
            if (!out[i] || out[i]->type != TextureType::strokes) continue;
            const TextureEntry& t = scene.surfaces[i].texture;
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

    if (any_slabs) {
        report.begin_stage("bvh");
        std::uint64_t strokes = 0, invalid = 0, umbilic = 0;
        json kmax = json::array();
        for (std::size_t i = 0; i < n; ++i) {
            if (!out[i] || !uses_slabs(out[i]->type)) continue;
            const TextureEntry& t = scene.surfaces[i].texture;
            if (out[i]->type == TextureType::strokes) {
                SlabStats st;
                out[i]->slabs = std::make_unique<Slabs>(
                    curvature_slabs(centres[i], curvature[i], t.stroke, &st));
                out[i]->centres = centres[i];
                out[i]->curvature = std::move(curvature[i]);
                invalid += st.skipped_invalid;
                umbilic += st.umbilic;
                kmax.push_back({{"surface", i},
                                {"k_max_per_mm", st.k_max},
                                {"mean_length_mm", st.mean_length_mm}});
            } else {
                // Random strokes need only the normal at each centre.
                const FieldProbe probe(*layers[i].volume, Kernel::trilinear);
                std::vector<vec3> normals(centres[i].size());
                for (std::size_t k = 0; k < centres[i].size(); ++k) {
                    const vec3 g = probe.at_world(centres[i][k]).gradient;
                    const double len = glm::length(g);
                    normals[k] = len > 0.0 ? -g / len : vec3(0.0);
                }
                out[i]->slabs =
                    std::make_unique<Slabs>(random_slabs(centres[i], normals, t.stroke, t.seed));
            }
            out[i]->bvh = std::make_unique<SlabBvh>(*out[i]->slabs);
            strokes += out[i]->slabs->size();
        }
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
