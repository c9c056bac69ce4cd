#include "volume/volume.h"

#include "core/error.h"
#include "core/memory.h"

namespace isoink {

mat3 Grid::index_to_world_linear() const {
    mat3 m = direction;
    for (int c = 0; c < 3; ++c) m[c] *= spacing[c];
    return m;
}

vec3 Grid::index_to_world(const vec3& p_index) const {
    return origin + index_to_world_linear() * p_index;
}

vec3 Grid::world_to_index(const vec3& p_world) const {
    return glm::inverse(index_to_world_linear()) * (p_world - origin);
}

vec3 Grid::gradient_to_world(const vec3& g_index) const {
    return glm::transpose(glm::inverse(index_to_world_linear())) * g_index;
}

Box Grid::world_bounds() const {
    Box box{vec3(1e300), vec3(-1e300)};
    const vec3 hi = vec3(glm::max(dims - 1, ivec3(0)));
    for (int c = 0; c < 8; ++c) {
        const vec3 corner((c & 1) ? hi.x : 0.0, (c & 2) ? hi.y : 0.0, (c & 4) ? hi.z : 0.0);
        const vec3 w = index_to_world(corner);
        box.lo = glm::min(box.lo, w);
        box.hi = glm::max(box.hi, w);
    }
    return box;
}

Volume::Volume(const Grid& grid, SampleType type, const std::string& what)
    : grid_(grid), type_(type) {
    const std::uint64_t bytes = grid.voxel_count() * sample_size(type);
    check_allocation(bytes, what);
    void* p = std::calloc(bytes ? bytes : 1, 1);
    if (!p) throw InputError(what + ": could not allocate " + format_bytes(bytes));
    storage_.reset(p, std::free);
}

Volume::Volume(const Grid& grid, SampleType type, void* malloced_samples)
    : grid_(grid), type_(type), storage_(malloced_samples, std::free) {}

Volume::Volume(const Grid& grid, SampleType type, std::shared_ptr<void> samples)
    : grid_(grid), type_(type), storage_(std::move(samples)) {}

Volume Volume::share() const {
    Volume v(grid_, type_, storage_);
    v.source = source;
    return v;
}

double Volume::value(int i, int j, int k) const {
    const std::uint64_t n = linear_index(i, j, k);
    return dispatch_sample_type(type_, [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        return double(samples<T>()[n]);
    });
}

void Volume::set_value(int i, int j, int k, double v) {
    const std::uint64_t n = linear_index(i, j, k);
    dispatch_sample_type(type_, [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        samples<T>()[n] = static_cast<T>(v);
    });
}

}  // namespace isoink
