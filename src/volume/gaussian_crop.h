// A Gaussian-smoothed float32 copy of one box of a volume's lattice: what a smooth reconstruction
// of a scale (lines.scale_mm) reads, without a smoothed copy of the whole volume.
#pragma once

#include "volume/volume.h"

namespace isoink {

// The samples of nodes lo … hi (inclusive, clamped to the lattice), each the value of the volume
// convolved with a Gaussian of standard deviation sigma_mm[a] mm along lattice axis a, truncated at
// 3σ with normalised weights, edge samples repeated beyond the lattice. The result's grid is the
// box's: same spacing and direction, origin at node lo. Separable (three passes over the box
// widened by the kernel's radius), parallel over lines; deterministic. Checked against the memory
// limit (two float32 copies of the widened box).
Volume gaussian_crop(const Volume& volume, ivec3 lo, ivec3 hi, const vec3& sigma_mm);

}  // namespace isoink
