// An Embree BVH over stroke slabs, answering "is this point inside a slab?" exactly: Embree
// culls by the slabs' bounds, and each candidate is tested as an oriented box. A point query has
// no parity to get wrong, so grazing rays need no special care.
#pragma once

#include "strokes/slabs.h"

#include <cstdint>

typedef struct RTCSceneTy* RTCScene;

namespace isoink {

class SlabBvh {
public:
    // The slabs must outlive the BVH. Built on the process's one device (embree_device.h).
    // Throws std::runtime_error naming Embree's error.
    explicit SlabBvh(const Slabs& slabs);
    ~SlabBvh();
    SlabBvh(const SlabBvh&) = delete;
    SlabBvh& operator=(const SlabBvh&) = delete;

    // The lowest index of a slab containing p (world mm), or −1. Thread-safe.
    int find(const vec3& p) const;
    const Slabs& slabs() const { return slabs_; }

private:
    const Slabs& slabs_;
    RTCScene scene_ = nullptr;
};

}  // namespace isoink
