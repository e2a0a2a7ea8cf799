#include "confgate/core/config_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "confgate/core/input_error.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using ::testing::AllOf;
using ::testing::HasSubstr;

// A small config: rate (number), name (text), sub {count (integer), <id>: text}, items [{x}].
struct Toy {
  double rate = 30.0;
  std::string name = "n";
  long long count = 2;
  std::vector<std::string> order;  // what was applied, in order
  std::vector<std::string> others;
  std::vector<double> items;
};

ConfigSection<Toy> toy_table() {
  ConfigSection<Toy> sub;
  sub.keys = {integer_key<Toy>("count", 1, 9, "how many", [](Toy& t) -> long long& { return t.count; })};
  sub.other = custom_key<Toy>("<id>", "text", "", "any other key",
                              [](Toy& t, const ConfigValue& v) { t.others.push_back(v.key + "=" + v.text("text")); });
  ConfigSection<Toy> item;
  item.keys = {custom_key<Toy>("x", "number", "[0, 1]", "a value",
                               [](Toy& t, const ConfigValue& v) { t.items.push_back(v.number(0, 1)); })};
  ConfigSection<Toy> root;
  root.keys = {
      // name before rate in the table: applied in that order whatever the file's order.
      custom_key<Toy>(
          "name", "text", "", "a name",
          [](Toy& t, const ConfigValue& v) {
            t.name = v.text("a name");
            t.order.push_back("name");
          },
          [](const Toy& t) { return t.name; }),
      number_key<Toy>("rate", 0, 100, true, "Hz", "frames per second", [](Toy& t) -> double& { return t.rate; }),
      section_key<Toy>("sub", "a section", sub),
      list_key<Toy>("items", "a list", item),
  };
  root.finish = [](Toy& t, const ConfigValue&) { t.order.push_back("finish"); };
  return root;
}

Toy read(const std::string& yaml, const std::string& file_name = "t.yaml") {
  confgate::test::TempDir dir;
  const auto file = dir.write(file_name, yaml);
  Toy toy;
  read_config_section(toy, toy_table(), file, load_yaml_file(file), "");
  return toy;
}

std::string error_of(const std::string& yaml) {
  return confgate::test::message_of<InputError>([&] { read(yaml); });
}

TEST(ConfigTable, AppliesKeysInTableOrderThenFinish) {
  const Toy t = read("rate: 12.5\nname: cam\nsub: {count: 4, zeta: a, alpha: b}\nitems: [{x: 0.25}, {x: 1}]\n");
  EXPECT_EQ(t.rate, 12.5);
  EXPECT_EQ(t.name, "cam");
  EXPECT_EQ(t.count, 4);
  EXPECT_EQ(t.order, (std::vector<std::string>{"name", "finish"}));
  // Other keys in the file's order, with their full key.
  EXPECT_EQ(t.others, (std::vector<std::string>{"sub.zeta=a", "sub.alpha=b"}));
  EXPECT_EQ(t.items, (std::vector<double>{0.25, 1.0}));
}

TEST(ConfigTable, KeysLeftOutKeepTheirDefaults) {
  const Toy t = read("{}\n");
  EXPECT_EQ(t.rate, 30.0);
  EXPECT_EQ(t.count, 2);
}

TEST(ConfigTable, ErrorsNameFileLineKeyAndWhy) {
  EXPECT_THAT(error_of("name: a\nrte: 3\n"),
              HasSubstr("t.yaml:2: column 'rte': unknown key; expected one of: items, name, rate, sub"));
  EXPECT_THAT(error_of("rate: 0\n"), HasSubstr("t.yaml:1: column 'rate': is 0, outside (0, 100] Hz"));
  EXPECT_THAT(error_of("sub:\n  count: 10\n"), HasSubstr("t.yaml:2: column 'sub.count': is 10, outside [1, 9]"));
  EXPECT_THAT(error_of("sub: 3\n"), HasSubstr("column 'sub': expected a mapping"));
  EXPECT_THAT(error_of("items: {x: 1}\n"), HasSubstr("column 'items': expected a list"));
  EXPECT_THAT(error_of("items:\n  - {x: 2}\n"), HasSubstr("t.yaml:2: column 'items.x': is 2, outside [0, 1]"));
  EXPECT_THAT(error_of("items:\n  - {y: 2}\n"), HasSubstr("column 'items.y': unknown key; expected one of: x"));
}

TEST(ConfigTable, ReferenceListsEveryKeyWithRangeAndDefault) {
  std::ostringstream out;
  const Toy defaults;
  write_config_reference(toy_table(), defaults, out);
  EXPECT_EQ(out.str(),
            "| key | type | values | default | description |\n"
            "|---|---|---|---|---|\n"
            "| `name` | text |  | `n` | a name |\n"
            "| `rate` | number | (0, 100] Hz | `30` | frames per second |\n"
            "| `sub` | mapping |  |  | a section |\n"
            "| `sub.count` | integer | [1, 9] | `2` | how many |\n"
            "| `sub.<id>` | text |  |  | any other key |\n"
            "| `items` | list of mappings |  |  | a list |\n"
            "| `items[].x` | number | [0, 1] |  | a value |\n");
  std::vector<std::string> keys;
  list_config_keys(toy_table(), "", keys);
  EXPECT_EQ(keys, (std::vector<std::string>{"name", "rate", "sub", "sub.count", "sub.<id>", "items", "items[].x"}));
}

TEST(ConfigTable, AVerticalBarInACellIsEscaped) {
  ConfigSection<Toy> s;
  s.keys = {custom_key<Toy>("a", "text", "x | y", "|v|", [](Toy&, const ConfigValue&) {})};
  std::ostringstream out;
  write_config_rows(s, Toy{}, "", out);
  EXPECT_EQ(out.str(), "| `a` | text | x \\| y |  | \\|v\\| |\n");
}

}  // namespace
