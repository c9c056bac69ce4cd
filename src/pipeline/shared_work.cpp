#include "pipeline/shared_work.h"

#include "core/memory.h"
#include "pipeline/scene_volumes.h"
#include "strokes/slabs.h"

#include <set>

namespace isoink {
namespace {

std::uint64_t loaded_bytes(const LoadedVolumes& l) {
    std::uint64_t bytes = 0;
    for (const auto& [name, v] : l.volumes) bytes += v.byte_count();
    for (const auto& [name, b] : l.blocks) {
        const ivec3 n = b.blocks();
        bytes += std::uint64_t(n.x) * std::uint64_t(n.y) * std::uint64_t(n.z) * 2 * sizeof(double);
    }
    return bytes;
}

// What a texture product holds, roughly: its points, curvatures, or slabs and their BVH.
std::uint64_t product_bytes(const std::vector<vec3>& v) { return v.size() * sizeof(vec3); }
std::uint64_t product_bytes(const std::vector<Curvature>& v) {
    return v.size() * sizeof(Curvature);
}
std::uint64_t product_bytes(const SurfaceTexture& t) {
    // Five vectors a slab, and about as much again in Embree's BVH over them.
    return t.slabs ? 2 * t.slabs->size() * 5 * sizeof(vec3) : 0;
}
std::uint64_t product_bytes(const SurfaceLineSetup& s) { return setup_bytes(s); }

const char* reused_reason = "same volumes as an earlier job of the batch";

}  // namespace

SharedWork::SharedWork(std::uint64_t budget_bytes) : budget_(budget_bytes) {}

const LoadedVolumes& SharedWork::volumes(const Scene& scene, Report& report) {
    const std::string key = loaded_volumes_key(scene);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
        if (it->key != key) continue;
        entries_.splice(entries_.begin(), entries_, it);
        LoadedVolumes& l = *entries_.front().loaded;
        check_film_size(scene);
        report.reuse_stage("load", reused_reason);
        report.reuse_stage("macrocells", reused_reason);
        // The same volumes, but what this scene asks of them (prescriptions, slice points).
        l.facts = volume_facts(scene);
        l.figure = figure_facts(scene, l.volumes, l.blocks);
        return l;
    }
    Entry e{key, std::make_unique<LoadedVolumes>(load_volumes(scene, report)), 0};
    ++loads_;
    e.bytes = loaded_bytes(*e.loaded);
    volume_bytes_ += e.bytes;
    entries_.push_front(std::move(e));
    // Least recently used first; the volumes of the job in hand stay.
    while (volume_bytes_ > budget_ && entries_.size() > 1) {
        volume_bytes_ -= entries_.back().bytes;
        entries_.pop_back();
        // Line setups read their volume (texture products hold copies of what they need).
        line_setups_.setups.clear();
    }
    return *entries_.front().loaded;
}

void SharedWork::finish_job(const FramePlan& plan) {
    ++jobs_;
    std::set<std::uint64_t> current;
    for (const PlannedSurface& s : plan.surfaces)
        for (std::uint64_t k : {s.centres_key, s.curvature_key, s.texture_key, s.lines_key})
            if (k) {
                last_use_[k] = jobs_;
                current.insert(k);
            }
    // Each product map, summed and trimmed alike.
    std::uint64_t total = 0;
    auto each_map = [&](auto&& f) {
        f(textures_.centres);
        f(textures_.curvature);
        f(textures_.textures);
        f(line_setups_.setups);
    };
    each_map([&](auto& map) {
        for (const auto& [k, v] : map) total += product_bytes(*v);
    });
    while (total > budget_) {
        // The least recently used key not of this job; none left: keep what this job made.
        std::uint64_t oldest = 0, when = jobs_;
        for (const auto& [k, used] : last_use_)
            if (!current.count(k) && used < when) {
                oldest = k;
                when = used;
            }
        if (when == jobs_) break;
        last_use_.erase(oldest);
        each_map([&](auto& map) {
            if (auto it = map.find(oldest); it != map.end()) {
                total -= product_bytes(*it->second);
                map.erase(it);
            }
        });
    }
}

}  // namespace isoink
