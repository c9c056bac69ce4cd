// isoink: illustrations of volume data, rendered on the CPU.
// Exit codes: 0 success; 1 bad input or a failed run; 2 a bad command line.
#include "cli/commands.h"
#include "core/error.h"
#include "core/memory.h"
#include "core/simd.h"

#include <csignal>
#include <cstdio>

int main(int argc, char** argv) {
    // A file-size limit (ulimit -f, a quota) makes a write fail with EFBIG, reported as an error
    // naming the file, instead of killing the process half-way.
    std::signal(SIGXFSZ, SIG_IGN);
    CLI::App app{
        "isoink: transparent isosurfaces with curvature-directed strokes and line drawings"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "Help for every subcommand");
    app.set_version_flag("--version", "isoink " ISOINK_VERSION);
    app.add_option_function<std::string>(
        "--max-memory",
        [](const std::string& s) { isoink::set_memory_limit_bytes(isoink::parse_memory_size(s)); },
        "Refuse volumes and images larger than this (e.g. 8G); default 75% of RAM");
    isoink::add_render_command(app);
    isoink::add_info_command(app);
    isoink::add_phantom_command(app);
    isoink::add_structure_command(app);
    isoink::add_probe_command(app);
    isoink::add_compare_command(app);
    isoink::add_study_command(app);
    isoink::add_figure_command(app);
    isoink::add_batch_command(app);
    isoink::add_view_command(app);
    isoink::add_dvh_command(app);
    isoink::add_gauge_command(app);
    try {
        isoink::limit_simd_from_environment();
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return 2;
    } catch (const isoink::UsageError& e) {
        std::fprintf(stderr, "isoink: %s\n", e.what());
        return 2;
    } catch (const isoink::InputError& e) {
        std::fprintf(stderr, "isoink: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "isoink: %s\n", e.what());
        return 1;
    }
    return 0;
}
