// `confgate-bench replay`: streaming replay against the parse limit of the
// same file, in the same run.
#pragma once

#include <CLI/CLI.hpp>

namespace confgate::bench {

void add_replay_bench_command(CLI::App& app);

}  // namespace confgate::bench
