#include <gtest/gtest.h>

#include "confgate/dds/diagnostics.hpp"

namespace {
using confgate::dds::Diagnostics;
using confgate::dds::EndpointQos;
using confgate::dds::incompatible_policies;

TEST(IncompatiblePolicies, StockRos2EndpointsMatchConfgatesAndTheRequestsThatCannot) {
  EndpointQos stock_writer;  // rclcpp default: reliable, volatile, infinite deadline and lease
  stock_writer.reliable = true;
  EndpointQos confgate_reader;  // requests nothing beyond reliable
  confgate_reader.reliable = true;
  confgate_reader.representations = {0, 2};
  EXPECT_TRUE(incompatible_policies(stock_writer, confgate_reader).empty());

  EndpointQos old_reader = confgate_reader;  // confgate before: deadline 0.5 s, lease 1 s
  old_reader.deadline_s = 0.5;
  old_reader.lease_s = 1.0;
  EXPECT_EQ(incompatible_policies(stock_writer, old_reader), (std::vector<std::string>{"DEADLINE", "LIVELINESS"}));

  EndpointQos best_effort_writer;
  EndpointQos transient_reader;
  transient_reader.reliable = true;
  transient_reader.durability = 1;
  EXPECT_EQ(incompatible_policies(best_effort_writer, transient_reader),
            (std::vector<std::string>{"RELIABILITY", "DURABILITY"}));

  EndpointQos xcdr2_writer;
  xcdr2_writer.representations = {2};
  xcdr2_writer.reliable = true;
  EXPECT_EQ(incompatible_policies(xcdr2_writer, EndpointQos{}),
            (std::vector<std::string>{"DATA_REPRESENTATION"}));  // default: XCDR1 only
  EXPECT_TRUE(incompatible_policies(xcdr2_writer, confgate_reader).empty());
  EndpointQos exclusive;
  exclusive.exclusive_ownership = true;
  EXPECT_EQ(incompatible_policies(EndpointQos{}, exclusive), (std::vector<std::string>{"OWNERSHIP"}));
}

TEST(Diagnostics, CountsPerTopicAndKeepsTheNewest) {
  Diagnostics d;
  d.report("rt/a/x", "one");
  d.report("rt/b/y", "two");
  d.report("rt/a/x", "one");
  EXPECT_EQ(d.count("rt/a/x"), 2u);
  EXPECT_EQ(d.count("rt/none"), 0u);
  EXPECT_EQ(d.total(), 3u);
  EXPECT_EQ(d.last({"rt/a/x", "rt/b/y"}), "one");
  EXPECT_EQ(d.last({"rt/b/y"}), "two");
  EXPECT_EQ(d.last({"rt/none"}), "");
  EXPECT_EQ(d.all(), (std::vector<std::string>{"one", "two"}));
}

}  // namespace
