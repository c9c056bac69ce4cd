// The subcommands of the isoink command line, each registered on the root CLI11 app.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace isoink {

struct Scene;       // scene/scene.h
class SharedWork;   // pipeline/shared_work.h
class CancelToken;  // core/cancel.h

void add_render_command(CLI::App& root);
void add_info_command(CLI::App& root);
void add_phantom_command(CLI::App& root);
void add_probe_command(CLI::App& root);
void add_compare_command(CLI::App& root);
void add_study_command(CLI::App& root);
void add_figure_command(CLI::App& root);
void add_batch_command(CLI::App& root);
void add_structure_command(CLI::App& root);
void add_view_command(CLI::App& root);
void add_dvh_command(CLI::App& root);
void add_gauge_command(CLI::App& root);

// What `render` does with a scene document once it is read: parse, render (a still or an
// animation), write the output and the report.
// The flags every subcommand takes, alike: --threads N (worker threads; the outputs are the same
// bits at any count) and -q/--quiet (no progress, no chatter on stderr; errors still print).
struct CommonFlags {
    int threads = 0;  // 0 = all cores
    bool quiet = false;
};
void add_common_flags(CLI::App* cmd, CommonFlags& flags);
// Holds TBB to flags.threads worker threads while it lives (none when 0).
class ThreadLimit {
public:
    explicit ThreadLimit(int threads);
    ~ThreadLimit();
    ThreadLimit(const ThreadLimit&) = delete;
    ThreadLimit& operator=(const ThreadLimit&) = delete;

private:
    void* control_ = nullptr;  // a tbb::global_control
};

struct RenderRequest {
    std::string output;  // overrides the scene's
    std::string report;  // "" = none
    std::string frames;  // "A:B" of an animation, or ""
    int threads = 0;     // 0 = all cores
    bool quiet = false;
    nlohmann::json extra = nlohmann::json::object();  // added to the report's top level
    SharedWork* shared = nullptr;         // a batch's volumes and texture products (stills only)
    const CancelToken* cancel = nullptr;  // a batch job's time limit (PipelineOptions::cancel)
};
void render_document(const nlohmann::json& doc, const std::string& context,
                     const std::string& base_dir, const RenderRequest& request);
// The same for a scene already parsed (`context` names it in messages). The outputs are checked
// (format, folder made) before anything loads, and a still's image and report are committed
// together (OutputGroup): a failed run leaves neither. An animation's frames are committed as
// they are rendered.
void render_parsed(Scene scene, const std::string& context, const RenderRequest& request);
// The image outputs render writes: .png .exr .tif .tiff, and .svg .pdf (lines and annotations).
const std::vector<std::string>& image_formats();

}  // namespace isoink
