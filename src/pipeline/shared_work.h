// What a batch keeps from one job to the next (DESIGN.md "Stage keys, caches and batches"): the
// volumes a scene loads, with their macrocells, kept by the names and identities of those volumes
// (path, size, modification time, load options), and by their stage keys the view-independent
// products: texture (marching cubes, centres, curvature, slabs and BVH) and line setups (the
// lines' smoothed field and surface scale). All are evicted least recently used first, within a
// share of the memory limit. Lines themselves and the raycast are per view.
#pragma once

#include "pipeline/build_textures.h"
#include "pipeline/line_stages.h"
#include "pipeline/scene_volumes.h"

#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <string>

namespace isoink {

class SharedWork {
public:
    // Keeps at most `budget_bytes` of volumes and macrocells, and as much of texture products.
    explicit SharedWork(std::uint64_t budget_bytes);

    // The scene's volumes: loaded (report stages load and macrocells) or taken from the cache
    // (both listed as reused). The facts and figure facts are the scene's own, resolved again.
    const LoadedVolumes& volumes(const Scene& scene, Report& report);
    // The texture products and line setups, trimmed to the budget after each job (the last
    // job's are kept).
    TextureCache& textures() { return textures_; }
    LineSetupCache& line_setups() { return line_setups_; }
    void finish_job(const FramePlan& plan);

    std::uint64_t volume_bytes() const { return volume_bytes_; }
    int volume_loads() const { return loads_; }

private:
    struct Entry {
        std::string key;
        std::unique_ptr<LoadedVolumes> loaded;
        std::uint64_t bytes = 0;
    };
    std::uint64_t budget_;
    std::list<Entry> entries_;  // most recently used first
    std::uint64_t volume_bytes_ = 0;
    int loads_ = 0;
    TextureCache textures_;
    LineSetupCache line_setups_;
    std::map<std::uint64_t, std::uint64_t> last_use_;  // texture product key → job counter
    std::uint64_t jobs_ = 0;
};

}  // namespace isoink
