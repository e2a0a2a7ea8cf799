// Every loader failure on a real .so fixture, plus lifetimes.
#include "confgate/core/loader.hpp"

#include <dlfcn.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "confgate/sdk/heading_predictor.hpp"
#include "confgate/sdk/hold_policy.hpp"
#include "confgate/sdk/reliability_proxy.hpp"
#include "confgate/sdk/toolchain.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using confgate::sdk::HoldPolicy;
using confgate::sdk::ReliabilityProxy;
using confgate::test::fixture_dir;

using confgate::test::message_of;
using ::testing::HasSubstr;

TEST(PluginLoader, FindsBuiltinsInTheBuildTree) {
  PluginLoader loader({confgate::test::builtin_plugin_dir()});
  std::vector<std::string> names;
  for (const auto& c : loader.classes()) names.push_back(c.entry.name);
  EXPECT_EQ(names, (std::vector<std::string>{"confgate/AnnPredictor",     "confgate/AreaProxy",
                                             "confgate/BoundedBlendHold", "confgate/DnnDetector",
                                             "confgate/FreezeHold",       "confgate/FusionHeadingPredictor",
                                             "confgate/InnovationProxy",  "confgate/LowPassHold",
                                             "confgate/MedianHold",       "confgate/MotionHeadingPredictor",
                                             "confgate/OnnxPredictor",    "confgate/OrientedBoxPredictor",
                                             "confgate/PinholePredictor", "confgate/RateLimitHold",
                                             "confgate/ScoreProxy",       "confgate/SimulatedCamera",
                                             "confgate/SpeedProxy",       "confgate/StabilityProxy",
                                             "confgate/UncertaintyProxy", "confgate/VideoDetector"}));
  EXPECT_TRUE(loader.diagnostics().empty());
}

TEST(PluginLoader, DefaultSearchPathLocatesBuiltinsWithoutEnvironment) {
  unsetenv("CONFGATE_PLUGIN_PATH");
  PluginLoader loader(PluginLoader::default_search_path());
  EXPECT_NO_THROW(loader.create<HoldPolicy>("confgate/FreezeHold"));
}

TEST(PluginLoader, PluginPathEnvironmentComesFirst) {
  setenv("CONFGATE_PLUGIN_PATH", (fixture_dir("configure_rejects").string() + ":/nonexistent").c_str(), 1);
  const auto path = PluginLoader::default_search_path();
  unsetenv("CONFGATE_PLUGIN_PATH");
  ASSERT_GE(path.size(), 3u);
  EXPECT_EQ(path[0], fixture_dir("configure_rejects"));
  EXPECT_EQ(path[1], "/nonexistent");
  PluginLoader loader(path);
  EXPECT_NO_THROW(loader.create<HoldPolicy>("fixture/Picky"));
  EXPECT_NO_THROW(loader.create<HoldPolicy>("confgate/FreezeHold"));
}

TEST(PluginLoader, LibraryNotFoundListsPathsTried) {
  PluginLoader loader({fixture_dir("missing_library")});
  const auto msg = message_of<LibraryNotFoundError>([&] { loader.create<ReliabilityProxy>("fixture/Missing"); });
  EXPECT_THAT(msg, HasSubstr("libconfgate_fixture_never_built.so"));
  EXPECT_THAT(msg, HasSubstr("confgate_fixture_never_built.so"));
  EXPECT_THAT(msg, HasSubstr("missing.xml"));
  EXPECT_THAT(msg, HasSubstr("Fix:"));
}

TEST(PluginLoader, DlopenErrorCarriesTheLinkerMessage) {
  PluginLoader loader({fixture_dir("dlopen_error")});
  const auto msg = message_of<LibraryLoadError>([&] { loader.create<ReliabilityProxy>("fixture/Unresolved"); });
  EXPECT_THAT(msg, HasSubstr("confgate_fixture_symbol_nobody_defines"));  // dlerror() names the symbol
  EXPECT_THAT(msg, HasSubstr("ldd"));
}

TEST(PluginLoader, MissingEntryPoint) {
  PluginLoader loader({fixture_dir("no_entry")});
  const auto msg = message_of<MissingEntryPointError>([&] { loader.create<ReliabilityProxy>("fixture/NoEntry"); });
  EXPECT_THAT(msg, HasSubstr("confgate_plugin_entry"));
  EXPECT_THAT(msg, HasSubstr("CONFGATE_EXPORT_PLUGIN"));
}

TEST(PluginLoader, AbiMismatchSaysExpectedAndFound) {
  PluginLoader loader({fixture_dir("abi_mismatch")});
  const auto msg = message_of<AbiMismatchError>([&] { loader.create<ReliabilityProxy>("fixture/FutureAbi"); });
  EXPECT_THAT(msg, HasSubstr("ABI version 999"));
  EXPECT_THAT(msg, HasSubstr("expects version " + std::to_string(CONFGATE_PLUGIN_ABI_VERSION)));
}

// SDK 3 gave predictors a per-stream context: a library of SDK 2 is refused
// with the fix, never called through the old vtable.
TEST(PluginLoader, ALibraryOfThePreviousSdkIsRefusedWithTheFix) {
  PluginLoader loader({fixture_dir("abi_v2")});
  const auto msg =
      message_of<AbiMismatchError>([&] { loader.create<confgate::sdk::HeadingPredictor>("fixture/OldPredictorAbi"); });
  EXPECT_THAT(msg, HasSubstr("ABI version 2, this runtime expects version 3"));
  EXPECT_THAT(msg, HasSubstr("rebuild the plugin against this confgate SDK"));
}

TEST(PluginLoader, ToolchainMismatchNamesBothSides) {
  PluginLoader loader({fixture_dir("toolchain_mismatch")});
  const auto msg = message_of<ToolchainMismatchError>([&] { loader.create<ReliabilityProxy>("fixture/OldAbiProxy"); });
  EXPECT_THAT(msg, HasSubstr("libfixture_old_abi_proxy.so"));
  EXPECT_THAT(msg, HasSubstr("libstdc++/old-abi;sdk-" CONFGATE_SDK_VERSION "'"));  // theirs
  EXPECT_THAT(msg, HasSubstr("this runtime with '" CONFGATE_TOOLCHAIN_TAG "'"));   // ours
  EXPECT_THAT(msg, HasSubstr("_GLIBCXX_USE_CXX11_ABI"));
}

TEST(PluginLoader, OneLibraryServesSeveralClassesOfSeveralFamilies) {
  const auto file = fixture_dir("multi_class") / "libfixture_multi_class.so";
  PluginLoader loader({fixture_dir("multi_class")});
  auto proxy = loader.create<ReliabilityProxy>("fixture/EvenFrameProxy");
  auto policy = loader.create<HoldPolicy>("fixture/OffsetPolicy", {{"offset", {"2.5", "test"}}});
  confgate::sdk::Observation o;
  o.frame = 4;
  EXPECT_TRUE(proxy->evaluate(o).pass);
  o.frame = 5;
  EXPECT_FALSE(proxy->evaluate(o).pass);
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(0.0, 10.0, 1)), 12.5);
  EXPECT_EQ(loader.describe("fixture/OffsetPolicy").parameters.size(), 1u);
  // The class the manifest declares but the library lacks: the error lists what it has.
  const auto msg = message_of<DescriptorMismatchError>([&] { loader.create<HoldPolicy>("fixture/NotInTheLibrary"); });
  EXPECT_THAT(msg, HasSubstr("multi_class.xml:4"));
  EXPECT_THAT(msg, HasSubstr("exports fixture/EvenFrameProxy, fixture/OffsetPolicy"));
  // One handle for both classes, held until the last instance of either goes.
  proxy.reset();
  void* still = dlopen(file.c_str(), RTLD_NOW | RTLD_NOLOAD);
  ASSERT_NE(still, nullptr) << "library unloaded while the policy lives";
  dlclose(still);
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(0.0, -1.0, 1)), 1.5);
}

TEST(PluginLoader, WrongFamilyNamesBothInterfacesAndAlternatives) {
  PluginLoader loader({confgate::test::builtin_plugin_dir()});
  const auto msg = message_of<WrongFamilyError>([&] { loader.create<ReliabilityProxy>("confgate/FreezeHold"); });
  EXPECT_THAT(msg, HasSubstr("confgate::sdk::HoldPolicy"));
  EXPECT_THAT(msg, HasSubstr("reliability proxy"));
  EXPECT_THAT(msg, HasSubstr("confgate/AreaProxy"));
  EXPECT_THAT(msg, HasSubstr("confgate/StabilityProxy"));
}

TEST(PluginLoader, UnknownClassListsAvailable) {
  PluginLoader loader({confgate::test::builtin_plugin_dir()});
  const auto msg = message_of<UnknownClassError>([&] { loader.create<ReliabilityProxy>("confgate/AreaProxi"); });
  EXPECT_THAT(msg, HasSubstr("confgate/AreaProxy, confgate/BoundedBlendHold"));
  EXPECT_THAT(msg, HasSubstr("confgate/VideoDetector"));
  EXPECT_THAT(msg, HasSubstr("CONFGATE_PLUGIN_PATH"));
}

TEST(PluginLoader, FactoryThrewCarriesTheMessage) {
  PluginLoader loader({fixture_dir("factory_throws")});
  const auto msg = message_of<FactoryError>([&] { loader.create<ReliabilityProxy>("fixture/Throws"); });
  EXPECT_THAT(msg, HasSubstr("camera calibration file missing"));
}

TEST(PluginLoader, ConfigureRejectionIsAParameterError) {
  PluginLoader loader({fixture_dir("configure_rejects")});
  const auto msg = message_of<ParameterError>([&] {
    loader.create<HoldPolicy>("fixture/Picky", {{"lower", {"5", "x.yaml:3"}}, {"upper", {"4", "x.yaml:4"}}});
  });
  EXPECT_THAT(msg, HasSubstr("lower must be below upper"));
  EXPECT_NO_THROW(loader.create<HoldPolicy>("fixture/Picky", {{"lower", {"3", ""}}, {"upper", {"4", ""}}}));
}

TEST(PluginLoader, DuplicateClassNamesBothManifests) {
  PluginLoader loader({fixture_dir("duplicate")});
  ASSERT_EQ(loader.diagnostics().size(), 1u);
  const auto msg = message_of<DuplicateClassError>([&] { loader.create<HoldPolicy>("fixture/Twice"); });
  EXPECT_THAT(msg, HasSubstr("duplicate_a.xml"));
  EXPECT_THAT(msg, HasSubstr("duplicate_b.xml"));
}

TEST(PluginLoader, DuplicateAcrossDirectoriesToo) {
  PluginLoader loader({confgate::test::builtin_plugin_dir(), confgate::test::builtin_plugin_dir() / ".." / "plugins"});
  EXPECT_TRUE(loader.diagnostics().empty()) << "the same directory twice is not a duplicate";
}

TEST(PluginLoader, MalformedManifestIsReportedWithFileAndLine) {
  PluginLoader loader({fixture_dir("malformed")});
  ASSERT_EQ(loader.diagnostics().size(), 1u);
  EXPECT_THAT(loader.diagnostics()[0], HasSubstr("broken.xml:"));
  const auto msg = message_of<UnknownClassError>([&] { loader.create<HoldPolicy>("fixture/Broken"); });
  EXPECT_THAT(msg, HasSubstr("Malformed manifests skipped"));
  EXPECT_THAT(msg, HasSubstr("broken.xml"));
}

TEST(PluginLoader, ManifestAndDescriptorMustAgree) {
  PluginLoader loader({fixture_dir("name_mismatch")});
  const auto msg = message_of<DescriptorMismatchError>([&] { loader.create<HoldPolicy>("fixture/SaidName"); });
  EXPECT_THAT(msg, HasSubstr("fixture/ActualName"));
  EXPECT_THAT(msg, HasSubstr("name_mismatch.xml:2"));
}

TEST(PluginLoader, InstanceKeepsLibraryLoadedAfterLoaderIsGoneAndItStaysMapped) {
  const auto file = fixture_dir("configure_rejects") / "libfixture_configure_rejects.so";
  PluginPtr<HoldPolicy> policy;
  {
    PluginLoader loader({fixture_dir("configure_rejects")});
    policy = loader.create<HoldPolicy>("fixture/Picky");
  }
  void* still = dlopen(file.c_str(), RTLD_NOW | RTLD_NOLOAD);
  ASSERT_NE(still, nullptr) << "library unloaded while an instance lives";
  dlclose(still);
  EXPECT_EQ(policy->issue(confgate::test::hold_context(7.0, 1.0, 1)), 7.0);  // code still mapped
  policy.reset();
  // And after the last instance too, until the process exits (RTLD_NODELETE):
  // a thread the plugin left behind must never run unmapped code.
  void* after = dlopen(file.c_str(), RTLD_NOW | RTLD_NOLOAD);
  EXPECT_NE(after, nullptr) << "library unmapped while a thread of it may still run";
  if (after != nullptr) dlclose(after);
}

TEST(PluginLoader, InstancesShareOneHandle) {
  PluginLoader loader({confgate::test::builtin_plugin_dir()});
  auto a = loader.create<ReliabilityProxy>("confgate/AreaProxy");
  auto b = loader.create<ReliabilityProxy>("confgate/AreaProxy");
  EXPECT_EQ(a.get_deleter().library, b.get_deleter().library);
  EXPECT_NE(a.get(), b.get());
}

TEST(PluginLoader, DescribeReportsParametersWithUnits) {
  PluginLoader loader({confgate::test::builtin_plugin_dir()});
  const auto d = loader.describe("confgate/StabilityProxy");
  ASSERT_EQ(d.parameters.size(), 2u);
  EXPECT_STREQ(d.parameters[0].name, "window");
  EXPECT_STREQ(d.parameters[0].default_value, "5");
  EXPECT_STREQ(d.parameters[0].unit, "frames");
  EXPECT_STREQ(d.parameters[1].name, "tau_sigma");
  EXPECT_STREQ(d.parameters[1].default_value, "0.256323");
  EXPECT_STREQ(d.parameters[1].unit, "deg");
  EXPECT_EQ(d.family, static_cast<std::uint32_t>(CONFGATE_FAMILY_RELIABILITY_PROXY));
}
}  // namespace
