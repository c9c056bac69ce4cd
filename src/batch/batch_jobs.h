// The jobs of `isoink batch`: read from a JSON Lines manifest or made as the cross product of
// --grid overrides of one scene, checked as a whole before anything renders, split into shards,
// and identified by a hash of their inputs so a resumed batch skips finished ones.
#pragma once

#include "scene/json_reader.h"
#include "scene/scene.h"

#include <cstdint>
#include <string>
#include <vector>

namespace isoink {

struct BatchJob {
    int line = 0;               // manifest line (1-based), or the grid index + 1
    std::string where;          // "MANIFEST:LINE" or "grid job N", for messages
    std::string scene;          // resolved path
    json set = json::object();  // key path → value, applied in order
    std::string output;         // resolved path
    std::string report;         // resolved path, or ""
    std::string dvh;            // resolved path of the DVH JSON (`isoink dvh --json`), or ""
};

// One job a line: {"scene": "a.json", "set": {"camera.orbit.azimuth_deg": 90}, "output":
// "out/a.png", "report": "out/a.json", "dvh": "out/a_dvh.json"}; `set`, `report` and `dvh`
// optional, blank lines and lines
// starting with # skipped, relative paths resolved against the manifest's folder. Outputs and
// reports must lie inside `output_root` ("" = the manifest's folder; symbolic links resolved),
// so a manifest from elsewhere cannot overwrite files beyond it. Throws InputError naming the
// line and the key.
std::vector<BatchJob> read_manifest(const std::string& path, const std::string& output_root = "");

// The cross product of --grid 'key=v1,v2,…' (the first grid varies slowest), each output named by
// the pattern with {index} or {index:04d} replaced by the job's index (from 0).
std::vector<BatchJob> grid_jobs(const std::string& scene, const std::vector<std::string>& grids,
                                const std::string& output_pattern);

// The scene document of a job: the scene file read, then each `set` applied. Throws InputError
// (the scene) or UsageError (a key path).
json job_document(const BatchJob& job);

// Checks every job before any renders: no two jobs write the same output or report, and every
// override applies to its scene (a scene that cannot be read fails only its own job, later).
// Throws InputError naming the first problem's job and key.
void check_jobs(const std::vector<BatchJob>& jobs);

// Which shard a process runs: --shard K/N; else a Slurm array's task: K = SLURM_ARRAY_TASK_ID
// and N = shard_count when given (so re-submitting some tasks, --array=3,5, runs shards 3 and
// 5 of the same N), or N from the array itself only when it is whole — ids 0 … N−1, step 1 —
// and otherwise an error that asks for --shard-count; else a Kubernetes Indexed Job's
// JOB_COMPLETION_INDEX with shard_count; else 0/1. Job i belongs to shard i mod N.
struct Shard {
    int index = 0, count = 1;
    std::string from = "default";  // where it came from, for the summary
};
Shard choose_shard(const std::string& flag, int shard_count);

// A hash of what a job's outputs depend on: its document after overrides (`scene` is it
// parsed), its output and report paths, the size and modification time of every input file the
// scene names, isoink's version, and the running executable's path, size and modification time.
std::string job_hash(const BatchJob& job, const json& document, const Scene& scene);
// The small file beside an output that holds its job's hash: removed before the job renders and
// written after its image and report, so it is there only when both are this hash's.
std::string hash_path(const std::string& output);
// Throws InputError when the job's scene is an animation: batch jobs are stills.
void refuse_animation(const BatchJob& job, const Scene& scene);

}  // namespace isoink
