#include "batch/batch_jobs.h"

#include "core/error.h"
#include "scene/scene.h"
#include "scene/scene_overrides.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#ifndef ISOINK_VERSION
#define ISOINK_VERSION "unknown"
#endif

namespace isoink {
namespace fs = std::filesystem;
namespace {

std::string resolve(const std::string& path, const fs::path& base) {
    const fs::path p(path);
    return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

std::string text_field(const json& j, const char* key, const std::string& where, bool required) {
    if (!j.contains(key)) {
        if (required) throw InputError(where + ": expected \"" + key + "\": a path, found nothing");
        return "";
    }
    if (!j[key].is_string() || j[key].get<std::string>().empty())
        throw InputError(where + ": \"" + key + "\": expected a path (a string), found " +
                         j[key].dump());
    return j[key].get<std::string>();
}

// FNV-1a, 64 bits, as 16 hex digits: enough to tell whether a job's inputs changed.
std::string fnv_hex(const std::string& text) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char out[17];
    std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
    return out;
}

// "size mtime" of a file, or of every file directly in a folder (a CT series).
void describe_input(const std::string& path, std::ostringstream& out) {
    std::error_code ec;
    auto one = [&](const fs::path& p) {
        const auto size = fs::file_size(p, ec);
        const auto time = fs::last_write_time(p, ec).time_since_epoch().count();
        out << p.string() << ' ' << (ec ? 0 : size) << ' ' << (ec ? 0 : time) << '\n';
    };
    if (fs::is_directory(path, ec)) {
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(path, ec))
            if (e.is_regular_file()) files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files) one(f);
    } else {
        one(path);
    }
}

int parse_int(const std::string& text, const std::string& what) {
    try {
        std::size_t used = 0;
        const int v = std::stoi(text, &used);
        if (used == text.size()) return v;
    } catch (const std::exception&) {
    }
    throw UsageError(what + ": expected a whole number, found '" + text + "'");
}

const char* env(const char* name) {
    const char* v = std::getenv(name);
    return v && *v ? v : nullptr;
}

// Whether `path`, with symbolic links in its existing part resolved, lies inside `root`.
bool inside(const fs::path& path, const fs::path& root) {
    std::error_code ep, er;
    const fs::path p = fs::weakly_canonical(fs::absolute(path), ep);
    const fs::path r = fs::weakly_canonical(fs::absolute(root), er);
    if (ep || er) return false;
    auto pi = p.begin();
    for (auto ri = r.begin(); ri != r.end(); ++ri, ++pi) {
        if (ri->empty()) continue;  // a trailing separator
        if (pi == p.end() || *pi != *ri) return false;
    }
    return true;
}

}  // namespace

std::vector<BatchJob> read_manifest(const std::string& path, const std::string& output_root) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot read the manifest");
    const fs::path base = fs::path(path).parent_path();
    const fs::path root =
        output_root.empty() ? (base.empty() ? fs::path(".") : base) : fs::path(output_root);
    const auto confine = [&](const BatchJob& job, const char* key, const std::string& file) {
        if (!file.empty() && !inside(file, root))
            throw InputError(job.where + ": \"" + key + "\": " + file + " lies outside " +
                             (output_root.empty() ? "the manifest's folder " : "--output-root ") +
                             fs::absolute(root).lexically_normal().string() +
                             "; a manifest writes only there (give --output-root DIR to allow "
                             "another folder)");
    };
    std::vector<BatchJob> jobs;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        const auto first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        BatchJob job;
        job.line = n;
        job.where = path + ":" + std::to_string(n);
        const json j = parse_json(line, job.where);
        if (!j.is_object())
            throw InputError(job.where + ": expected a JSON object, found " + j.dump());
        for (auto it = j.begin(); it != j.end(); ++it)
            if (it.key() != "scene" && it.key() != "set" && it.key() != "output" &&
                it.key() != "report" && it.key() != "dvh")
                throw InputError(job.where + ": unknown key \"" + it.key() +
                                 "\"; expected scene, set, output, report, dvh");
        job.scene = resolve(text_field(j, "scene", job.where, true), base);
        job.output = resolve(text_field(j, "output", job.where, true), base);
        const std::string report = text_field(j, "report", job.where, false);
        if (!report.empty()) job.report = resolve(report, base);
        confine(job, "output", job.output);
        confine(job, "report", job.report);
        const std::string dvh = text_field(j, "dvh", job.where, false);
        if (!dvh.empty()) job.dvh = resolve(dvh, base);
        confine(job, "dvh", job.dvh);
        if (j.contains("set")) {
            if (!j["set"].is_object())
                throw InputError(job.where + ": \"set\": expected an object of key paths, found " +
                                 j["set"].dump());
            job.set = j["set"];
        }
        jobs.push_back(std::move(job));
    }
    if (jobs.empty()) throw InputError(path + ": the manifest holds no jobs");
    return jobs;
}

std::vector<BatchJob> grid_jobs(const std::string& scene, const std::vector<std::string>& grids,
                                const std::string& pattern) {
    if (pattern.find("{index") == std::string::npos)
        throw UsageError("batch --grid: -o " + pattern +
                         ": expected {index} or {index:04d} where each job's number goes");
    std::vector<std::pair<std::string, std::vector<json>>> axes;
    for (const std::string& g : grids) {
        const auto eq = g.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == g.size())
            throw UsageError("batch --grid " + g + ": expected key.path=v1,v2,…");
        std::vector<json> values;
        std::stringstream ss(g.substr(eq + 1));
        for (std::string v; std::getline(ss, v, ',');) {
            try {
                values.push_back(parse_json(v, "batch --grid " + g));
            } catch (const JsonDepthError&) {
                throw;
            } catch (const InputError&) {  // not JSON: the text itself
                values.emplace_back(v);
            }
        }
        axes.emplace_back(g.substr(0, eq), values);
    }
    // A grid is a list the batch checks and hashes as a whole before it renders: its size is
    // bounded (and no product of value counts can wrap).
    constexpr std::size_t max_jobs = 100000;
    std::size_t total = 1;
    std::string sizes;
    for (const auto& a : axes) {
        sizes += (sizes.empty() ? "" : " × ") + std::to_string(a.second.size());
        total *= a.second.size();
        if (total > max_jobs)
            throw UsageError("batch --grid: the grids make more than " + std::to_string(max_jobs) +
                             " jobs (" + sizes + (&a == &axes.back() ? "" : " × …") +
                             "); split the batch into several");
    }
    std::vector<BatchJob> jobs;
    for (std::size_t i = 0; i < total; ++i) {
        BatchJob job;
        job.line = int(i) + 1;
        job.where = "grid job " + std::to_string(i);
        job.scene = scene;
        std::size_t rest = i;
        for (std::size_t a = axes.size(); a-- > 0;) {
            const auto& values = axes[a].second;
            job.set[axes[a].first] = values[rest % values.size()];
            rest /= values.size();
        }
        std::string out = pattern;
        const auto at = out.find("{index");
        const auto close = out.find('}', at);
        if (close == std::string::npos) throw UsageError("batch: -o " + pattern + ": unclosed {");
        const std::string spec = out.substr(at + 6, close - at - 6);  // "" or ":04d"
        int width = 0;
        if (!spec.empty()) {
            if (spec.size() < 3 || spec[0] != ':' || spec.back() != 'd')
                throw UsageError("batch: -o " + pattern + ": expected {index} or {index:0Nd}");
            width = parse_int(spec.substr(1, spec.size() - 2), "batch -o " + pattern);
            if (width > 12)
                throw UsageError("batch: -o " + pattern + ": at most 12 digits in {index:0Nd}");
        }
        std::string number = std::to_string(i);
        if (int(number.size()) < width) number.insert(0, std::size_t(width) - number.size(), '0');
        out.replace(at, close - at + 1, number);
        job.output = fs::path(out).lexically_normal().string();
        jobs.push_back(std::move(job));
    }
    return jobs;
}

json job_document(const BatchJob& job) {
    json doc = read_scene_json(job.scene);
    for (auto it = job.set.begin(); it != job.set.end(); ++it)
        set_override(doc, it.key(), it.value(), it.key() + "=" + it.value().dump());
    return doc;
}

void check_jobs(const std::vector<BatchJob>& jobs) {
    std::map<std::string, std::string> written;  // path → the job that writes it
    auto claim = [&](const std::string& path, const BatchJob& job) {
        const auto [it, fresh] = written.emplace(fs::absolute(path).lexically_normal(), job.where);
        if (!fresh)
            throw InputError(job.where + ": writes " + path + ", which " + it->second +
                             " writes too");
    };
    for (const BatchJob& job : jobs) {
        claim(job.output, job);
        if (!job.report.empty()) claim(job.report, job);
        if (!job.dvh.empty()) claim(job.dvh, job);
        // Overrides must apply to their scene; a scene that cannot be read or rendered fails
        // its own job when it runs, and the batch goes on.
        json doc;
        try {
            doc = read_scene_json(job.scene);
        } catch (const std::exception&) {
            continue;
        }
        for (auto it = job.set.begin(); it != job.set.end(); ++it) {
            try {
                set_override(doc, it.key(), it.value(), it.key() + "=" + it.value().dump());
            } catch (const std::exception& e) {
                throw InputError(job.where + ": " + e.what());
            }
        }
    }
}

Shard choose_shard(const std::string& flag, int shard_count) {
    Shard s;
    if (!flag.empty()) {
        const auto slash = flag.find('/');
        if (slash == std::string::npos)
            throw UsageError("batch --shard " + flag + ": expected K/N, e.g. 0/4");
        s.index = parse_int(flag.substr(0, slash), "batch --shard");
        s.count = parse_int(flag.substr(slash + 1), "batch --shard");
        s.from = "--shard";
    } else if (const char* id = env("SLURM_ARRAY_TASK_ID")) {
        // The task id is the shard index itself: a re-submitted subset of tasks keeps its ids.
        s.index = parse_int(id, "SLURM_ARRAY_TASK_ID");
        s.from = "Slurm array";
        if (shard_count > 0) {
            s.count = shard_count;
        } else {
            // N from the array only when the array is the whole batch: 0 … N−1, step 1.
            const char* min = env("SLURM_ARRAY_TASK_MIN");
            const char* max = env("SLURM_ARRAY_TASK_MAX");
            const char* count = env("SLURM_ARRAY_TASK_COUNT");
            const char* step = env("SLURM_ARRAY_TASK_STEP");
            const int lo = min ? parse_int(min, "SLURM_ARRAY_TASK_MIN") : -1;
            const int hi = max ? parse_int(max, "SLURM_ARRAY_TASK_MAX") : -1;
            const int n = count ? parse_int(count, "SLURM_ARRAY_TASK_COUNT") : -1;
            const int by = step ? parse_int(step, "SLURM_ARRAY_TASK_STEP") : 1;
            if (!(lo == 0 && hi >= 0 && n == hi + 1 && by == 1))
                throw UsageError("batch: this Slurm array (tasks " + std::string(min ? min : "?") +
                                 "…" + (max ? max : "?") + ", " + (count ? count : "?") +
                                 " of them" +
                                 (step ? ", step " + std::string(step) : std::string()) +
                                 ") is not the whole batch 0…N−1, so its size does not say N: give "
                                 "--shard-count N, the shard count of the whole batch (e.g. 8 for "
                                 "--array=0-7, also when re-submitting --array=3,5)");
            s.count = n;
        }
    } else if (const char* index = env("JOB_COMPLETION_INDEX")) {
        if (shard_count < 1)
            throw UsageError(
                "batch: JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job): give "
                "--shard-count N, the Job's completions");
        s.index = parse_int(index, "JOB_COMPLETION_INDEX");
        s.count = shard_count;
        s.from = "Kubernetes Indexed Job";
    }
    if (s.count < 1 || s.index < 0 || s.index >= s.count)
        throw UsageError("batch: shard " + std::to_string(s.index) + "/" + std::to_string(s.count) +
                         " (from " + s.from + "): expected 0 ≤ K < N");
    return s;
}

std::string job_hash(const BatchJob& job, const json& document, const Scene& scene) {
    std::ostringstream text;
    text << "isoink " << ISOINK_VERSION << '\n' << document.dump() << '\n';
    text << "output " << job.output << "\nreport " << job.report << '\n';
    if (!job.dvh.empty()) text << "dvh " << job.dvh << '\n';
    for (const VolumeEntry& v : scene.volumes) {
        if (!v.file.empty()) describe_input(v.file, text);
        if (!v.plan.empty()) describe_input(v.plan, text);
    }
    // The program itself (path, size, modification time): a rebuilt isoink whose version string
    // did not change renders again rather than trusting outputs of another build.
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) describe_input(exe.string(), text);
    return fnv_hex(text.str());
}

std::string hash_path(const std::string& output) { return output + ".job"; }

void refuse_animation(const BatchJob& job, const Scene& scene) {
    if (scene.animation.frames > 0)
        throw InputError(job.scene +
                         " is an animation; batch jobs are stills (render animations with "
                         "`isoink render`, or one job per frame)");
}

}  // namespace isoink
