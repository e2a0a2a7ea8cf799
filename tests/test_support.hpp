// Paths and helpers shared by the unit tests.
#pragma once

#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "confgate/core/loader.hpp"
#include "confgate/sdk/hold_policy.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::test {

// The build's paths, in one generated file (test_paths.cpp.in), so that no
// other test file's compile depends on where the checkout is (ccache hits
// across clones).
extern const char* const kBuildPluginDir;
extern const char* const kFixtureDir;
extern const char* const kSourceDir;
extern const char* const kSharedDir;

inline std::filesystem::path builtin_plugin_dir() { return kBuildPluginDir; }
inline std::filesystem::path fixture_dir(const std::string& name) { return std::filesystem::path(kFixtureDir) / name; }
inline std::filesystem::path source_dir() { return kSourceDir; }
inline std::filesystem::path shared_dir() { return kSharedDir; }

/// The message of the Error that fn throws; a test failure (and "") when it
/// throws nothing or something else.
template <typename Error, typename Fn>
std::string message_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no exception";
  return {};
}

/// The context of a HOLD frame after an earlier command, as the engine
/// builds it (observation and verdicts left empty).
inline sdk::PolicyContext hold_context(double previous, double prediction, std::uint32_t hold_count) {
  sdk::PolicyContext c;
  c.prediction = prediction;
  c.previous_command = previous;
  c.has_previous = true;
  c.action = sdk::Action::kHold;
  c.reason = sdk::Reason::kProxyFailed;
  c.hold_count = hold_count;
  return c;
}

/// An EXECUTE frame's context.
inline sdk::PolicyContext execute_context(double previous, double prediction) {
  sdk::PolicyContext c = hold_context(previous, prediction, 0);
  c.action = sdk::Action::kExecute;
  c.reason = sdk::Reason::kExecuted;
  return c;
}

/// The same context with a time step.
inline sdk::PolicyContext with_dt(sdk::PolicyContext c, double dt) {
  c.dt = dt;
  return c;
}

/// A loader that sees only the built-in plugins (no environment influence).
inline core::PluginLoader& builtin_loader() {
  static core::PluginLoader loader({builtin_plugin_dir()});
  return loader;
}

/// A fresh directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("confgate-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, const std::string& content) const {
    const auto file = path_ / name;
    std::ofstream(file) << content;
    return file;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace confgate::test
