// Seconds as a Fast DDS Duration_t.
#pragma once

#include <cstdint>

#include <fastrtps/rtps/common/Time_t.h>

namespace confgate::dds::detail {

inline eprosima::fastrtps::Duration_t duration(double s) {
  const auto sec = static_cast<std::int32_t>(s);
  return {sec, static_cast<std::uint32_t>((s - sec) * 1e9)};
}

}  // namespace confgate::dds::detail
