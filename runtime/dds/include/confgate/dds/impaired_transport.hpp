// A UDPv4 transport that loses and reorders datagrams on purpose, for fault
// tests where netem is not available (no sch_netem in the kernel, no root in
// the container). It sits in Fast DDS as a ChainingTransport, so it impairs
// everything the participant sends and receives: user data, heartbeats,
// ACKNACKs and discovery alike, as a lossy link would.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

namespace confgate::dds {

struct LinkImpairment {
  double loss_percent = 0.0;     // of datagrams, each direction
  double reorder_percent = 0.0;  // of received datagrams held back and delivered after the next one
  std::uint64_t seed = 1;
  bool active() const noexcept { return loss_percent > 0 || reorder_percent > 0; }
};

/// Counters shared by the descriptor and the transports Fast DDS creates from copies of it.
struct ImpairmentCounters {
  std::atomic<std::uint64_t> sent{0}, send_dropped{0}, received{0}, receive_dropped{0}, reordered{0};
};

struct ImpairedTransportDescriptor : eprosima::fastdds::rtps::ChainingTransportDescriptor {
  ImpairedTransportDescriptor(std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> udp,
                              const LinkImpairment& impairment);
  eprosima::fastdds::rtps::TransportInterface* create_transport() const override;

  LinkImpairment impairment;
  std::shared_ptr<ImpairmentCounters> counters = std::make_shared<ImpairmentCounters>();
};

}  // namespace confgate::dds
