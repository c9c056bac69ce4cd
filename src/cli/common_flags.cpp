// The flags every subcommand takes (cli/commands.h: CommonFlags), and the thread limit they set.
#include "cli/commands.h"

#include <tbb/global_control.h>

namespace isoink {

void add_common_flags(CLI::App* cmd, CommonFlags& flags) {
    cmd->add_option("--threads", flags.threads,
                    "Worker threads (default: all cores); the outputs are the same at any count")
        ->check(CLI::Range(1, 1024));
    cmd->add_flag("-q,--quiet", flags.quiet, "No progress or notes on stderr (errors still print)");
}

ThreadLimit::ThreadLimit(int threads) {
    if (threads > 0)
        control_ = new tbb::global_control(tbb::global_control::max_allowed_parallelism,
                                           std::size_t(threads));
}

ThreadLimit::~ThreadLimit() { delete static_cast<tbb::global_control*>(control_); }

}  // namespace isoink
