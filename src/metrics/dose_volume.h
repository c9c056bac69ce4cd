// Dose–volume histograms of regions given by signed-distance fields (positive inside; a ROI's
// field, contours/contour_field.h), over the dose as stored — its trilinear interpolant, the one
// the figures draw. The region is the trilinear field's inside, {φ > 0}: each cell of the
// field's grid whose corners are all outside is skipped, one whose corners are all inside is
// sampled at n_inside³ stratified points (the dose varies across it), and one the surface or the
// dose grid's edge crosses at n_boundary³, each point kept where φ > 0. Every point carries its
// share of the cell's volume and the dose there. Points outside the dose grid count in the
// volume and in `outside_mm3`, with no dose; the statistics are over the rest (coverage_pct says
// how much that is).
#pragma once

#include "volume/volume.h"

#include <optional>
#include <vector>

namespace isoink {

struct DvhOptions {
    // Per axis, in a cell wholly inside; 0: two per dose voxel along the field's cell,
    // ⌈2 h_field / h_dose⌉ clamped to [1, 4] (1 for a 1 mm field in a 2 or 3 mm dose: 1.6× faster
    // on the shared plans, the worst D error on bench/dvh_vs_peers.py 0.23 % against 0.10 %).
    int inside_samples = 2;
    int boundary_samples = 4;  // per axis, in a cell the surface crosses
};

// A region's dose distribution: the volume of its samples in each of 65536 bins spanning the
// dose grid's range (bins of 1.3 mGy for an 84 Gy grid), counted in whole samples per bin so the
// sums are exact and the same at any thread count; D_x and V_D interpolate within a bin.
struct RegionDose {
    double lo_gy = 0.0, bin_gy = 1.0;   // the first bin's lower edge, the bins' width
    std::vector<double> volume_mm3;     // per bin, inside the dose grid
    double volume_mm3_total = 0.0;      // the region's, inside and outside the dose grid
    double outside_mm3 = 0.0;           // of it, outside the dose grid
    double min_gy = 0.0, max_gy = 0.0;  // of its samples (exact)
    double covered_mm3() const { return volume_mm3_total - outside_mm3; }
};

// Throws InputError when either volume holds a NaN where it is read.
RegionDose region_dose(const Volume& field, const Volume& dose, const DvhOptions& options = {});

struct DvhStats {
    double volume_cc = 0.0, min_gy = 0.0, mean_gy = 0.0, max_gy = 0.0;
    double d98_gy = 0.0, d95_gy = 0.0, d50_gy = 0.0, d2_gy = 0.0;
    std::optional<double> v95_pct, v100_pct;  // with a prescription
    double coverage_pct = 100.0;              // of the region inside the dose grid
};

// D_x: the highest dose that at least x % of the region's sampled volume receives.
double dose_at_volume(const RegionDose& r, double percent);
// V_D: the percent of the region's sampled volume receiving at least `gy`.
double volume_at_dose(const RegionDose& r, double gy);
// `prescription_gy` ≤ 0: none (no V95/V100).
DvhStats dvh_stats(const RegionDose& r, double prescription_gy);

// The cumulative DVH at `bins` + 1 doses from 0 to `max_gy`: the percent of the sampled volume
// receiving at least each.
std::vector<double> cumulative_dvh(const RegionDose& r, double max_gy, int bins);

// The volume (mm³) where the dose's trilinear interpolant is at least `gy`, over the dose grid,
// each cell sampled at n³ points (the prescription isodose volume of the Paddick index).
double isodose_volume_mm3(const Volume& dose, double gy, int samples = 4);

// Paddick's conformity index (TV_PIV)² / (TV · PIV) and the ICRU 83 homogeneity index
// (D2 − D98) / D50 of a target.
double paddick_conformity(const RegionDose& target, double prescription_gy, double piv_mm3);
double homogeneity_index(const DvhStats& target);

}  // namespace isoink
