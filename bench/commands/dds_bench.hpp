// DDS measurements between real processes: latency and security.
#pragma once

#include <CLI/CLI.hpp>

namespace confgate::bench {

/// Adds latency, security and the internal echo peer to the app.
void add_dds_bench_commands(CLI::App& app);

}  // namespace confgate::bench
