// `isoink view SCENE.json | PLAN_DIR`: a local web server inside this process, serving the page
// that looks around a scene (src/view/): progressive frames from the render pipeline, layers,
// the CT plane and levels edited, the view saved as a scene. The URL (with its random token) is
// the first line on stdout; Ctrl-C stops the server.
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "figure/figure_scene.h"
#include "scene/scene.h"
#include "scene/scene_overrides.h"
#include "view/view_server.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>

extern char** environ;

namespace isoink {
namespace {

namespace fs = std::filesystem;

struct ViewArgs {
    std::string scene, bind = "127.0.0.1", save_to;
    std::vector<std::string> sets;
    int port = 0;
    bool no_browser = false;
    CommonFlags common;
};

// The desktop's browser, as xdg-open finds it; a machine without one is told how to go on.
void open_browser(const std::string& url) {
    const char* argv[] = {"xdg-open", url.c_str(), nullptr};
    pid_t pid = 0;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    const int rc =
        posix_spawnp(&pid, "xdg-open", &actions, nullptr, const_cast<char**>(argv), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0)
        std::fprintf(stderr, "isoink: no browser to open (xdg-open: %s); open the URL above\n",
                     std::strerror(rc));
}

void run_view(const ViewArgs& a) {
    if (!a.save_to.empty()) prepare_output(a.save_to, "scene", {".json"});
    json doc;
    std::string context = a.scene, base_dir;
    if (fs::is_directory(a.scene)) {
        // A plan folder opens as `isoink figure` would build it.
        FigureOptions o;
        o.folder = a.scene;
        FigureScene f = figure_scene(o);
        doc = std::move(f.doc);
        doc.erase("output");
        context = "figure " + a.scene;
        if (!a.common.quiet)
            for (const std::string& c : f.choices) std::fprintf(stderr, "isoink: %s\n", c.c_str());
    } else {
        doc = read_scene_json(a.scene);
        base_dir = fs::path(a.scene).parent_path().string();
    }
    for (const std::string& s : a.sets) apply_override(doc, s);
    // Ctrl-C and SIGTERM reach one thread, which stops the server (no work in a handler).
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    // A client that stops reading must not kill the server.
    signal(SIGPIPE, SIG_IGN);
    const ThreadLimit threads(a.common.threads);
    ViewSession session(doc, context, base_dir);
    ViewServerOptions options;
    options.bind = a.bind;
    options.port = a.port;
    options.save_to = a.save_to.empty() ? "" : fs::absolute(a.save_to).string();
    ViewServer server(session, options);
    server.bind();
    std::printf("%s\n", server.url().c_str());
    std::fflush(stdout);
    if (!a.common.quiet)
        std::fprintf(stderr, "isoink: serving %s; Ctrl-C stops\n", context.c_str());
    if (!a.no_browser) open_browser(server.url());
    std::thread waiter([&] {
        int sig = 0;
        sigwait(&stop_signals, &sig);
        server.stop();
    });
    server.serve();
    // Stopped by a signal: the waiter has returned. Otherwise wake it.
    pthread_kill(waiter.native_handle(), SIGTERM);
    waiter.join();
}

}  // namespace

void add_view_command(CLI::App& root) {
    auto args = std::make_shared<ViewArgs>();
    CLI::App* cmd = root.add_subcommand(
        "view", "Look around a scene or plan folder in a browser; save the view as a scene");
    cmd->add_option("scene", args->scene, "Scene file (JSON) or a plan's export folder")
        ->required();
    cmd->add_option("--port", args->port, "Port (0: any free one)")->check(CLI::Range(0, 65535));
    cmd->add_option("--bind", args->bind,
                    "Address to listen on (default 127.0.0.1, this machine only)");
    cmd->add_flag("--no-browser", args->no_browser, "Do not open a browser");
    cmd->add_option("--save-to", args->save_to,
                    "Where the page's Save writes the scene (else the browser downloads it)");
    cmd->add_option("--set", args->sets, "Override a scene key: key.path=value (repeatable)");
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_view(*args); });
}

}  // namespace isoink
