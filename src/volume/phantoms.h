// Synthetic volumes with known answers: sphere, torus and ellipsoid fields whose isosurface
// curvatures have closed forms, the Marschner–Lobb test signal, and a synthetic treatment plan
// (an ellipsoidal target and the dose of crossing beams around it).
#pragma once

#include "volume/volume.h"

#include <map>
#include <string>
#include <vector>

namespace isoink {

// Named numeric parameters ("size", "radius_mm", ...). Unknown names are an error.
using PhantomParams = std::map<std::string, double>;

struct PhantomInfo {
    const char* name;
    const char* summary;
    std::vector<std::pair<const char*, double>> defaults;  // parameter, default value
    double suggested_isovalue;
};

const std::vector<PhantomInfo>& phantom_catalogue();

// Builds phantom `name` (sphere, torus, ellipsoid, marschner_lobb, dose, dose_target) as float32,
// centred on the world origin. Throws InputError for an unknown name or parameter, or a size
// outside [2, 2048].
Volume make_phantom(const std::string& name, const PhantomParams& params = {});

// Fields in world millimetres, exposed for tests that need the analytic truth.
// Sphere: radius_mm − |p|, so isovalue 0 is the sphere and larger values lie inside.
double sphere_field(const vec3& p, double radius_mm);
// Torus about z: r − distance to the tube's centre circle of radius R.
double torus_field(const vec3& p, double major_mm, double minor_mm);
// Ellipsoid: (1 − |p / axes|) · min(axes): isovalue 0 is the ellipsoid, roughly a signed distance.
double ellipsoid_field(const vec3& p, const vec3& axes_mm);
// Marschner & Lobb 1994 on [−1, 1]³ with f_M = 6, α = 0.25; isovalue 0.5.
double marschner_lobb(const vec3& p, double f_m = 6.0, double alpha = 0.25);

}  // namespace isoink
