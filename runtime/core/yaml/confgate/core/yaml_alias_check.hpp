// Aliases in a YAML config, checked on the parser's events before the
// document is built: an alias to a node still being defined (a cycle, which
// yaml-cpp builds into a node graph that every walk recurses through for
// ever) is refused, and so is a document whose aliases expand to more nodes
// or deeper than any config needs (an alias bomb: 10 levels of 9 aliases is
// 10^9 nodes in 440 bytes). Each is an InputError with the file and line.
#pragma once

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "confgate/core/input_error.hpp"

namespace confgate::core {

/// Nodes a config may hold once its aliases are expanded, and how deep.
inline constexpr std::uint64_t kMaxYamlNodes = 100'000;
inline constexpr std::size_t kMaxYamlDepth = 64;

namespace detail {

class AliasCheck final : public YAML::EventHandler {
 public:
  explicit AliasCheck(std::filesystem::path file) : file_(std::move(file)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    leaf(mark, anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    for (const Open& open : open_)
      if (open.anchor == anchor && anchor != YAML::NullAnchor)
        throw InputError(file_, line(mark), "",
                         "an alias refers to the node it is part of (a cycle): a config cannot hold itself");
    const auto it = sizes_.find(anchor);
    add(mark, it == sizes_.end() ? 1 : it->second);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    std::uint64_t size;  // this node and everything below it, aliases expanded
  };
  static std::size_t line(const YAML::Mark& mark) { return static_cast<std::size_t>(mark.line + 1); }
  void add(const YAML::Mark& mark, std::uint64_t nodes) {
    total_ += nodes;
    if (!open_.empty()) open_.back().size += nodes;
    if (total_ > kMaxYamlNodes)
      throw InputError(file_, line(mark), "",
                       "its aliases expand to more than " + std::to_string(kMaxYamlNodes) +
                           " nodes (an alias bomb?): no config is that large");
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) sizes_[anchor] = 1;
    add(mark, 1);
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (open_.size() >= kMaxYamlDepth)
      throw InputError(file_, line(mark), "",
                       "is nested deeper than " + std::to_string(kMaxYamlDepth) + " levels: no config is that deep");
    add(mark, 1);
    open_.push_back({anchor, 0});
  }
  void close() {
    const Open done = open_.back();
    open_.pop_back();
    if (done.anchor != YAML::NullAnchor) sizes_[done.anchor] = done.size + 1;
    if (!open_.empty()) open_.back().size += done.size;
  }

  std::filesystem::path file_;
  std::vector<Open> open_;
  std::map<YAML::anchor_t, std::uint64_t> sizes_;
  std::uint64_t total_ = 0;
};

}  // namespace detail

/// Throws InputError for an alias cycle, an expansion beyond kMaxYamlNodes
/// or a nesting beyond kMaxYamlDepth; YAML::ParserException for a syntax
/// error (the caller reports it as it does for YAML::Load).
inline void check_yaml_aliases(const std::filesystem::path& file, const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  detail::AliasCheck check(file);
  while (parser.HandleNextDocument(check)) {
  }
}

}  // namespace confgate::core
