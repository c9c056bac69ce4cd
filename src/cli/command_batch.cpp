// `isoink batch`: many stills in one process, from a manifest or a grid of overrides, one shard
// of them when the batch is split across processes or machines, resumable after a failure.
#include "batch/batch_jobs.h"
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/memory.h"
#include "pipeline/plan_dvh.h"
#include "pipeline/shared_work.h"

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace isoink {
namespace {

struct BatchArgs {
    std::string input;  // manifest, or the scene with --grid
    std::vector<std::string> grids;
    std::string output, shard, summary, output_root;
    int shard_count = 0;
    CommonFlags common;
    double job_time_limit = 0.0;  // seconds, 0 = none
    bool resume = false;
};

std::string read_small_file(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string s = ss.str();
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return s;
}

// Cancels `token` when `seconds` (> 0) pass before this object is destroyed: a job's time limit.
class TimeLimit {
public:
    TimeLimit(CancelToken& token, double seconds) {
        if (!(seconds > 0.0)) return;
        watcher_ = std::thread([this, &token, seconds] {
            std::unique_lock<std::mutex> lock(mutex_);
            if (!done_cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                                   [this] { return done_; }))
                token.cancel("over the job's time limit (--job-time-limit)");
        });
    }
    ~TimeLimit() {
        if (!watcher_.joinable()) return;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            done_ = true;
        }
        done_cv_.notify_one();
        watcher_.join();
    }
    TimeLimit(const TimeLimit&) = delete;
    TimeLimit& operator=(const TimeLimit&) = delete;

private:
    std::mutex mutex_;
    std::condition_variable done_cv_;
    bool done_ = false;
    std::thread watcher_;
};

void run_batch(const BatchArgs& a) {
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    if (a.grids.empty() && !a.output.empty())
        throw UsageError("batch: -o names the outputs of a --grid; a manifest names its own");
    if (!a.grids.empty() && a.output.empty())
        throw UsageError("batch --grid: give -o PATTERN, e.g. -o 'out/{index:04d}.png'");
    const std::vector<BatchJob> jobs = a.grids.empty() ? read_manifest(a.input, a.output_root)
                                                       : grid_jobs(a.input, a.grids, a.output);
    // The whole list is checked on every shard, so every shard refuses the same bad batch.
    check_jobs(jobs);
    const Shard shard = choose_shard(a.shard, a.shard_count);
    const ThreadLimit threads(a.common.threads);

    // Volumes and texture products carried from job to job, each within a quarter of the
    // memory limit.
    SharedWork shared(memory_limit_bytes() / 4);
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < jobs.size(); ++i)
        if (int(i % std::size_t(shard.count)) == shard.index) mine.push_back(i);
    // Outputs' folders are made (a grid's -o 'out/{index:04d}.png' names a folder of its own).
    for (std::size_t i : mine)
        for (const std::string& path : {jobs[i].output, jobs[i].report, jobs[i].dvh}) {
            const std::filesystem::path folder = std::filesystem::path(path).parent_path();
            std::error_code ec;
            if (!path.empty() && !folder.empty() &&
                !std::filesystem::create_directories(folder, ec) && ec)
                throw InputError("batch: " + jobs[i].where + ": cannot make the folder " +
                                 folder.string() + " for " + path + ": " + ec.message());
        }
    // A resumed batch first removes what killed runs left half-written beside its outputs.
    int stale = 0;
    if (a.resume)
        for (std::size_t i : mine)
            for (const std::string& path :
                 {jobs[i].output, jobs[i].report, jobs[i].dvh, hash_path(jobs[i].output)})
                if (!path.empty()) stale += remove_stale_temps(path);
    const bool progress = !a.common.quiet && isatty(STDERR_FILENO);
    int done = 0, skipped = 0;
    json failed = json::array();
    for (std::size_t n = 0; n < mine.size(); ++n) {
        const BatchJob& job = jobs[mine[n]];
        if (progress) {
            const int finished = done + skipped + int(failed.size());
            const double eta = done > 0 ? seconds() / done * double(mine.size() - n) : 0.0;
            std::fprintf(
                stderr, "\rbatch: %d/%zu, %zu failed%s", finished, mine.size(), failed.size(),
                done > 0 ? (", ETA " + std::to_string(int(eta + 0.5)) + " s  ").c_str() : "  ");
        }
        try {
            const json doc = job_document(job);
            Scene scene = parse_scene(doc, job.scene,
                                      std::filesystem::path(job.scene).parent_path().string());
            refuse_animation(job, scene);
            const std::string hash = job_hash(job, doc, scene);
            if (a.resume && std::filesystem::exists(job.output) &&
                (job.report.empty() || std::filesystem::exists(job.report)) &&
                (job.dvh.empty() || std::filesystem::exists(job.dvh)) &&
                read_small_file(hash_path(job.output)) == hash) {
                ++skipped;
                continue;
            }
            // The hash is the last thing written: removed first, so a run killed anywhere after
            // this leaves outputs without a hash, which --resume renders again.
            std::error_code gone;
            std::filesystem::remove(hash_path(job.output), gone);
            if (gone)
                throw InputError(hash_path(job.output) +
                                 ": cannot remove the old hash: " + gone.message());
            RenderRequest request;
            request.output = job.output;
            request.report = job.report;
            request.quiet = true;
            request.extra = {{"batch_job", job.where}};
            request.shared = &shared;
            CancelToken token;
            request.cancel = &token;
            const TimeLimit limit(token, a.job_time_limit);
            // The DVH reads the volumes the render kept in the batch's cache.
            std::optional<Scene> for_dvh;
            if (!job.dvh.empty()) for_dvh = scene;
            render_parsed(std::move(scene), job.scene, request);
            if (for_dvh) {
                Report r;
                r.set_echo(false);
                json j = dvh_json(scene_dvhs(*for_dvh, shared.volumes(*for_dvh, r), {}, r));
                j["warnings"] = r.to_json().value("warnings", json::array());
                write_text_file(job.dvh, j.dump(2) + "\n");
            }
            write_text_file(hash_path(job.output), hash + "\n");
            ++done;
        } catch (const std::exception& e) {
            if (progress) std::fprintf(stderr, "\n");
            std::fprintf(stderr, "isoink: batch: %s: %s\n", job.where.c_str(), e.what());
            failed.push_back({{"job", job.where},
                              {"line", job.line},
                              {"output", job.output},
                              {"message", e.what()}});
        }
    }
    if (progress) std::fprintf(stderr, "\r");
    const double total = seconds();
    if (!a.common.quiet)
        std::fprintf(stderr,
                     "batch: shard %d/%d: %d rendered, %d skipped, %zu failed in %.1f s (volume "
                     "sets loaded: %d)\n",
                     shard.index, shard.count, done, skipped, failed.size(), total,
                     shared.volume_loads());
    if (!a.summary.empty()) {
        const json summary = {
            {"input", a.input},
            {"shard", {{"index", shard.index}, {"count", shard.count}, {"from", shard.from}}},
            {"jobs", mine.size()},
            {"done", done},
            {"skipped", skipped},
            {"failed", failed},
            {"volume_loads", shared.volume_loads()},
            {"stale_temps_removed", stale},
            {"seconds", total}};
        write_text_file(a.summary, summary.dump(2) + "\n");
    }
    if (!failed.empty())
        throw InputError("batch: " + std::to_string(failed.size()) + " of " +
                         std::to_string(mine.size()) + " jobs failed (listed above)");
}

}  // namespace

void add_batch_command(CLI::App& root) {
    auto args = std::make_shared<BatchArgs>();
    CLI::App* cmd = root.add_subcommand(
        "batch",
        "Render many stills in one process: a JSON Lines manifest, or a grid of overrides");
    cmd->add_option("input", args->input,
                    "Manifest (.jsonl: one {\"scene\", \"set\", \"output\", \"report\"} a line), "
                    "or the scene of a --grid")
        ->required();
    cmd->add_option("--grid", args->grids,
                    "key.path=v1,v2,… (repeatable): one job for each combination");
    cmd->add_option("-o,--output", args->output,
                    "With --grid: output pattern with {index} or {index:04d}");
    cmd->add_option("--shard", args->shard,
                    "K/N: run the jobs i with i mod N = K (default: Slurm array or Kubernetes "
                    "Indexed Job environment, else all)");
    cmd->add_option("--shard-count", args->shard_count,
                    "N, the shard count of the whole batch: with a Kubernetes Indexed Job's "
                    "JOB_COMPLETION_INDEX, and with a Slurm array that is not 0…N−1 (a "
                    "re-submitted subset, a stepped array)")
        ->check(CLI::Range(1, 1 << 20));
    cmd->add_option("--output-root", args->output_root,
                    "A manifest's outputs and reports must lie in this folder (default: the "
                    "manifest's folder; / allows any)");
    cmd->add_option("--job-time-limit", args->job_time_limit,
                    "Seconds a job may take; one over it is stopped at its next check (a tile, "
                    "a macrocell, a stage) and reported as failed, and the batch goes on")
        ->check(CLI::Range(0.0, 1e9));
    cmd->add_flag("--resume", args->resume,
                  "Skip jobs whose output exists with the hash of the same inputs");
    cmd->add_option("--summary", args->summary,
                    "Write a JSON summary: jobs done, skipped, failed (with messages), seconds");
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_batch(*args); });
}

}  // namespace isoink
