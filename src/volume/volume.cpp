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

std::uint64_t Grid::checked_voxel_count(const std::string& what) const {
    std::uint64_t n = 1;
    for (int a = 0; a < 3; ++a) {
        if (dims[a] < 1)
            throw InputError(what + ": axis " + std::to_string(a) + " has " +
                             std::to_string(dims[a]) + " samples; expected at least 1");
        // n ≤ max_voxels < 2^37 and dims[a] < 2^31, so the product cannot wrap before the test.
        n *= std::uint64_t(dims[a]);
        if (n > max_voxels)
            throw InputError(what + ": " + std::to_string(dims.x) + " × " + std::to_string(dims.y) +
                             " × " + std::to_string(dims.z) +
                             " samples is more than isoink's limit of 2^36 voxels");
    }
    return n;
}

std::uint64_t Grid::byte_count(SampleType type, const std::string& what) const {
    return checked_voxel_count(what) * sample_size(type);
}

Volume::Volume(const Grid& grid, SampleType type, const std::string& what)
    : grid_(grid), type_(type) {
    const std::uint64_t bytes = grid.byte_count(type, what);
    check_allocation(bytes, what);
    storage_ = allocate_zeroed(bytes, what);
}

// The storage is taken before the check, so a refused grid still frees the reader's buffer.
Volume::Volume(const Grid& grid, SampleType type, void* malloced_samples)
    : grid_(grid), type_(type), storage_(malloced_samples, std::free) {
    grid.byte_count(type, "volume");
}

Volume::Volume(const Grid& grid, SampleType type, std::shared_ptr<void> samples)
    : grid_(grid), type_(type), storage_(std::move(samples)) {
    grid.byte_count(type, "volume");
}

Volume Volume::share() const {
    Volume v;  // this grid was checked when it was made (and an empty Volume has none to check)
    v.grid_ = grid_;
    v.type_ = type_;
    v.storage_ = storage_;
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
    known_finite = false;
}

}  // namespace isoink
