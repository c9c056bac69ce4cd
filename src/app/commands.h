// The subcommands of the isoink command line, each registered on the root CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

namespace isoink {

void add_render_command(CLI::App& root);
void add_info_command(CLI::App& root);
void add_phantom_command(CLI::App& root);
void add_probe_command(CLI::App& root);
void add_compare_command(CLI::App& root);
void add_study_command(CLI::App& root);

}  // namespace isoink
