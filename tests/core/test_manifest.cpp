#include "confgate/core/manifest.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "confgate/core/loader_errors.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using ::testing::HasSubstr;

std::string error_of(const std::string& xml) {
  confgate::test::TempDir dir;
  const auto file = dir.write("m.xml", xml);
  return confgate::test::message_of<ManifestError>([&] { read_manifest(file); });
}

TEST(Manifest, ReadsPluginlibStyleManifest) {
  confgate::test::TempDir dir;
  const auto file = dir.write("m.xml",
                              "<library path=\"my_proxy\">\n"
                              "  <class name=\"lab/MyProxy\" type=\"lab::MyProxy\"\n"
                              "         base_class_type=\"confgate::sdk::ReliabilityProxy\">\n"
                              "    <description>Judges frames.</description>\n"
                              "  </class>\n"
                              "</library>\n");
  const Manifest m = read_manifest(file);
  EXPECT_EQ(m.library, "my_proxy");
  ASSERT_EQ(m.classes.size(), 1u);
  EXPECT_EQ(m.classes.at(0).name, "lab/MyProxy");
  EXPECT_EQ(m.classes.at(0).type, "lab::MyProxy");
  EXPECT_EQ(m.classes.at(0).base_class_type, "confgate::sdk::ReliabilityProxy");
  EXPECT_EQ(m.classes.at(0).description, "Judges frames.");
  EXPECT_EQ(m.classes.at(0).line, 2);
  const auto candidates = library_candidates(m);
  ASSERT_EQ(candidates.size(), 3u);
  EXPECT_EQ(candidates[0], dir.path() / "libmy_proxy.so");
}

TEST(Manifest, ExplicitSoNameIsTakenAsIs) {
  Manifest m;
  m.file = "/opt/x/m.xml";
  m.library = "sub/libthing.so";
  EXPECT_EQ(library_candidates(m), std::vector<std::filesystem::path>{"/opt/x/sub/libthing.so"});
}

TEST(Manifest, SyntaxErrorNamesLine) {
  const auto msg = error_of("<library path=\"x\">\n  <class name=\"a\"\n</library>\n");
  EXPECT_THAT(msg, HasSubstr("m.xml:"));
  EXPECT_THAT(msg, HasSubstr("XML error"));
}

TEST(Manifest, MissingAttributeNamesElementAndLine) {
  const auto msg = error_of("<library path=\"x\">\n\n  <class name=\"a\" type=\"t\"/>\n</library>\n");
  EXPECT_THAT(msg, HasSubstr("m.xml:3"));
  EXPECT_THAT(msg, HasSubstr("base_class_type"));
}

TEST(Manifest, WrongRootAndMissingClass) {
  EXPECT_THAT(error_of("<plugin/>"), HasSubstr("expected <library>"));
  EXPECT_THAT(error_of("<library path=\"x\"/>"), HasSubstr("declares no <class>"));
  EXPECT_THAT(error_of("<library path=\"x\"><class name=\"a\" type=\"t\" base_class_type=\"b\"/>\n"
                       "<class name=\"a\" type=\"u\" base_class_type=\"b\"/></library>"),
              HasSubstr("m.xml:2: class 'a' is declared twice (first on line 1)"));
}

TEST(Manifest, ListsEveryClassOfAMultiClassLibrary) {
  confgate::test::TempDir dir;
  const auto file =
      dir.write("m.xml",
                "<library path=\"lab_plugins\">\n"
                "  <class name=\"lab/A\" type=\"lab::A\" base_class_type=\"confgate::sdk::ReliabilityProxy\"/>\n"
                "  <class name=\"lab/B\" type=\"lab::B\" base_class_type=\"confgate::sdk::HoldPolicy\">\n"
                "    <description>Issues.</description>\n"
                "  </class>\n"
                "</library>\n");
  const Manifest m = read_manifest(file);
  ASSERT_EQ(m.classes.size(), 2u);
  EXPECT_EQ(m.classes[0].name, "lab/A");
  EXPECT_EQ(m.classes[0].line, 2);
  EXPECT_EQ(m.classes[1].name, "lab/B");
  EXPECT_EQ(m.classes[1].base_class_type, "confgate::sdk::HoldPolicy");
  EXPECT_EQ(m.classes[1].description, "Issues.");
}
}  // namespace
