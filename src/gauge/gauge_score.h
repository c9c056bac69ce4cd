// `isoink gauge score KIT ANSWERS.json…`: observers' settings against the kit's key
// (metrics/gauge_stats.h): per texture, per view and per surface (transparent or target) the
// mean and median angular error with a bootstrap 95 % interval, the slant and tilt errors, the
// error after each observer's best bas-relief correction (Cole et al. 2009), the error of an
// observer answering at random (from the key), and each observer's consistency over repeated
// trials; the settings themselves, and plots of the error by texture and against the probe's
// curvature. Answer files are checked before anything is counted: each names its observer and
// the kit it answers, and every setting a trial of that kit, once, as a unit normal facing the
// eye — else an InputError naming the file and the trial.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace isoink {

struct GaugeScoreOptions {
    std::string kit;                   // the kit's folder (its key.json)
    std::vector<std::string> answers;  // answer files, one per observer session
    std::string output;                // REPORT folder: score.json and the plots; "" for none
    int resamples = 4000;              // bootstrap resamples
    std::uint64_t seed = 1;            // the bootstrap's
};

// The score as written to REPORT/score.json:
// {"kit", "settings": n, "mean_deg", "chance_mean_deg", "observers_list": [codes],
//  "textures": {NAME: {"n", "mean_deg", "median_deg", "ci95_deg": [lo, hi], "slant_mean_deg",
//                      "tilt_mean_deg", "affine_mean_deg", "chance_mean_deg",
//                      "consistency_deg"}},
//  "views": {VIEW: {same}}, "surfaces": {"transparent"|"target": {same}},
//  "by_view": {VIEW: {TEXTURE: {same}}} (several views), "observers": {CODE: {same, "file",
//  "affine": {IMAGE: {"lambda", "mu", "nu", "pairs", "mean_deg", "affine_mean_deg"}}}},
//  "trials": [{"observer", "id", "texture", "view", "error_deg", "k1", "k2", "ms"}]}
nlohmann::json score_gauge_kit(const GaugeScoreOptions& options);

}  // namespace isoink
