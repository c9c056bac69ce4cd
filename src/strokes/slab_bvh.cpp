#include "strokes/slab_bvh.h"

#include "strokes/embree_device.h"

#include <embree3/rtcore.h>

#include <limits>
#include <stdexcept>
#include <string>

namespace isoink {
namespace {

void bounds_function(const RTCBoundsFunctionArguments* args) {
    const Slabs& slabs = *static_cast<const Slabs*>(args->geometryUserPtr);
    const Box b = slabs.bounds(args->primID);
    // Embree stores floats: widen by a relative ulp-scale margin so no contained point is culled.
    const vec3 pad = 1e-5 * (glm::abs(b.lo) + glm::abs(b.hi)) + vec3(1e-6);
    args->bounds_o->lower_x = float(b.lo.x - pad.x);
    args->bounds_o->lower_y = float(b.lo.y - pad.y);
    args->bounds_o->lower_z = float(b.lo.z - pad.z);
    args->bounds_o->upper_x = float(b.hi.x + pad.x);
    args->bounds_o->upper_y = float(b.hi.y + pad.y);
    args->bounds_o->upper_z = float(b.hi.z + pad.z);
}

struct Query {
    const Slabs* slabs;
    vec3 p;
    int found;
};

bool point_query(RTCPointQueryFunctionArguments* args) {
    Query& q = *static_cast<Query*>(args->userPtr);
    const int id = int(args->primID);
    if ((q.found < 0 || id < q.found) && q.slabs->contains(std::size_t(id), q.p)) q.found = id;
    return false;  // the query radius is unchanged
}

}  // namespace

SlabBvh::SlabBvh(const Slabs& slabs) : slabs_(slabs) {
    RTCDevice device = embree_device();
    scene_ = rtcNewScene(device);
    if (!scene_) check_embree("creating the slab BVH's scene");
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geom, unsigned(slabs.size()));
    rtcSetGeometryUserData(geom, const_cast<Slabs*>(&slabs));
    rtcSetGeometryBoundsFunction(geom, bounds_function, const_cast<Slabs*>(&slabs));
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene_);
    try {
        check_embree("building the slab BVH");
    } catch (...) {
        rtcReleaseScene(scene_);  // the destructor does not run for a constructor that throws
        throw;
    }
}

SlabBvh::~SlabBvh() {
    if (scene_) rtcReleaseScene(scene_);
}

int SlabBvh::find(const vec3& p) const {
    if (slabs_.size() == 0) return -1;
    RTCPointQuery query;
    query.x = float(p.x);
    query.y = float(p.y);
    query.z = float(p.z);
    query.time = 0.0f;
    // A small radius: the query point is rounded to float, the boxes were widened to match.
    query.radius = float(1e-5 * (std::abs(p.x) + std::abs(p.y) + std::abs(p.z)) + 1e-6);
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    Query q{&slabs_, p, -1};
    rtcPointQuery(scene_, &query, &context, point_query, &q);
    return q.found;
}

}  // namespace isoink
