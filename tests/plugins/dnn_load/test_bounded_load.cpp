#include "bounded_load.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <thread>

namespace confgate::dnn_load {
namespace {

// Sanitized builds load in process, unbounded (bounded_load.cpp says why).
#if defined(__SANITIZE_ADDRESS__)
#define SKIP_WHEN_SANITIZED() GTEST_SKIP() << "sanitized builds load in process, unbounded"
#else
#define SKIP_WHEN_SANITIZED() (void)0
#endif

LoadLimits limits(std::size_t mib, double seconds) {
  LoadLimits l;
  l.max_memory_bytes = mib << 20;
  l.timeout_s = seconds;
  return l;
}

TEST(BoundedLoad, AProbeThatSucceedsIsAccepted) {
  EXPECT_EQ(run_bounded(limits(64, 10), [] { return std::string(); }), "");
}

TEST(BoundedLoad, AProbesOwnReasonIsReturned) {
  EXPECT_EQ(run_bounded(limits(64, 10), [] { return std::string("bad graph"); }), "bad graph");
}

TEST(BoundedLoad, AnAllocationPastTheCapIsRefusedAsMemory) {
  SKIP_WHEN_SANITIZED();
  // 4 GiB asked for under a 64 MiB cap: refused in the child, the parent untouched.
  const std::string why = run_bounded(limits(64, 30), [] {
    // Through a volatile pointer, so the compiler cannot elide the allocation.
    void* (*volatile allocate)(std::size_t) = &::operator new;
    void* block = allocate(std::size_t{4} << 30);
    std::memset(block, 1, 4096);
    return std::string("allocated");
  });
  EXPECT_NE(why.find("max_load_memory_mb"), std::string::npos) << why;
  EXPECT_NE(why.find("64 MiB"), std::string::npos) << why;
}

TEST(BoundedLoad, AProbeThatRunsTooLongIsKilledAtTheTimeout) {
  SKIP_WHEN_SANITIZED();
  const auto started = std::chrono::steady_clock::now();
  const std::string why = run_bounded(limits(64, 0.3), [] {
    std::this_thread::sleep_for(std::chrono::seconds(30));
    return std::string();
  });
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_NE(why.find("load_timeout_s"), std::string::npos) << why;
  EXPECT_LT(elapsed, 10.0);
}

TEST(BoundedLoad, AProbeThatCrashesIsRefusedWithTheSignal) {
  SKIP_WHEN_SANITIZED();
  const std::string why = run_bounded(limits(64, 10), []() -> std::string { std::abort(); });
  EXPECT_NE(why.find("signal 6"), std::string::npos) << why;
}

TEST(BoundedLoad, LimitsComeFromTheParametersAndIgnoreNonsense) {
  EXPECT_EQ(limits_from(16, 2).max_memory_bytes, std::size_t{16} << 20);
  EXPECT_EQ(limits_from(16, 2).timeout_s, 2.0);
  EXPECT_EQ(limits_from(-1, std::nan("")).max_memory_bytes, LoadLimits{}.max_memory_bytes);
  EXPECT_EQ(limits_from(-1, std::nan("")).timeout_s, LoadLimits{}.timeout_s);
}

}  // namespace
}  // namespace confgate::dnn_load
