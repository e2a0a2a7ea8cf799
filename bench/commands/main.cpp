// confgate-bench: the measurement commands, apart from the product CLI.
// They start real `confgate node` processes (the CLI installed beside this
// binary) and time them against raw Fast DDS peers.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "dds_bench.hpp"
#include "fleet_bench.hpp"
#include "replay_bench.hpp"

int main(int argc, char** argv) {
  CLI::App app{"confgate-bench: performance of confgate between real processes on this machine (DDS, replay)"};
  app.set_version_flag("--version", CONFGATE_VERSION);
  confgate::bench::add_dds_bench_commands(app);
  confgate::bench::add_fleet_bench_commands(app);
  confgate::bench::add_replay_bench_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "confgate-bench: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
