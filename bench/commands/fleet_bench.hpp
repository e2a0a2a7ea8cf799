// confgate-bench fleet: many UAV-UGV pairs through a (sharded) gate, with
// the load generated in processes of its own (`fleet-load`, internal).
#pragma once

#include <CLI/CLI.hpp>

namespace confgate::bench {

/// Adds fleet and the internal fleet-load generator to the app.
void add_fleet_bench_commands(CLI::App& app);

}  // namespace confgate::bench
