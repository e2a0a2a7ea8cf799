#include "confgate/dds/diagnostics.hpp"

#include <algorithm>
#include <cstdio>

namespace confgate::dds {

namespace {
constexpr std::int16_t kXcdr1 = 0;  // DataRepresentationId XCDR_DATA_REPRESENTATION
}

std::vector<std::string> incompatible_policies(const EndpointQos& writer, const EndpointQos& reader) {
  std::vector<std::string> out;
  if (reader.reliable && !writer.reliable) out.push_back("RELIABILITY");
  if (reader.durability > writer.durability) out.push_back("DURABILITY");
  if (reader.deadline_s < writer.deadline_s) out.push_back("DEADLINE");
  if (reader.liveliness > writer.liveliness || reader.lease_s < writer.lease_s) out.push_back("LIVELINESS");
  if (reader.exclusive_ownership != writer.exclusive_ownership) out.push_back("OWNERSHIP");
  // The writer uses the first representation it offers; the reader must accept it.
  const std::int16_t used = writer.representations.empty() ? kXcdr1 : writer.representations.front();
  const bool accepted = reader.representations.empty()
                            ? used == kXcdr1
                            : std::find(reader.representations.begin(), reader.representations.end(), used) !=
                                  reader.representations.end();
  if (!accepted) out.push_back("DATA_REPRESENTATION");
  return out;
}

void Diagnostics::report(const std::string& topic, const std::string& text) noexcept {
  try {
    std::lock_guard lock(mutex_);
    TopicState& t = topics_[topic];
    ++t.count;
    ++total_;
    t.last = text;
    t.last_order = ++order_;
    if (std::find(seen_.begin(), seen_.end(), text) == seen_.end()) {
      seen_.push_back(text);
      std::fprintf(stderr, "confgate node: WARN: %s\n", text.c_str());
    }
  } catch (...) {  // out of memory: the problem goes uncounted, never thrown into DDS
  }
}

std::uint64_t Diagnostics::count(const std::string& topic) const {
  std::lock_guard lock(mutex_);
  const auto it = topics_.find(topic);
  return it == topics_.end() ? 0 : it->second.count;
}

std::string Diagnostics::last(const std::vector<std::string>& topics) const {
  std::lock_guard lock(mutex_);
  const TopicState* newest = nullptr;
  for (const auto& name : topics) {
    const auto it = topics_.find(name);
    if (it != topics_.end() && (newest == nullptr || it->second.last_order > newest->last_order)) newest = &it->second;
  }
  return newest ? newest->last : std::string();
}

std::uint64_t Diagnostics::total() const {
  std::lock_guard lock(mutex_);
  return total_;
}

std::vector<std::string> Diagnostics::all() const {
  std::lock_guard lock(mutex_);
  return seen_;
}

}  // namespace confgate::dds
