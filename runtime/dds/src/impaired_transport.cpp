#include "confgate/dds/impaired_transport.hpp"

#include <mutex>
#include <random>
#include <unordered_map>
#include <vector>

#include <fastdds/rtps/transport/ChainingTransport.h>

namespace confgate::dds {
namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::rtps::octet;

namespace {

class ImpairedTransport final : public rtps::ChainingTransport {
 public:
  explicit ImpairedTransport(const ImpairedTransportDescriptor& d)
      : rtps::ChainingTransport(d), descriptor_(d), rng_(d.impairment.seed) {}

  rtps::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(eprosima::fastrtps::rtps::SenderResource* low, const octet* buffer, uint32_t size,
            eprosima::fastrtps::rtps::LocatorsIterator* begin, eprosima::fastrtps::rtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    ++descriptor_.counters->sent;
    if (roll(descriptor_.impairment.loss_percent)) {
      ++descriptor_.counters->send_dropped;
      return true;  // the datagram left and the link ate it
    }
    return low->send(buffer, size, begin, end, timeout);
  }

  // Runs on the receive thread of each input channel. A held-back datagram is
  // delivered right after the next one on the same channel: a swap, as
  // netem's reorder produces; one that is never followed counts as lost.
  void receive(rtps::TransportReceiverInterface* next, const octet* buffer, uint32_t size, const Locator_t& local,
               const Locator_t& remote) override {
    ++descriptor_.counters->received;
    if (roll(descriptor_.impairment.loss_percent)) {
      ++descriptor_.counters->receive_dropped;
      return;
    }
    Held released;
    bool hold = false;
    {
      std::lock_guard lock(mutex_);
      Held& h = held_[next];
      if (h.full) {
        released = std::move(h);
        h.full = false;
      } else if (roll_locked(descriptor_.impairment.reorder_percent)) {
        h.data.assign(buffer, buffer + size);
        h.local = local;
        h.remote = remote;
        h.full = true;
        hold = true;
      }
    }
    if (hold) return;
    next->OnDataReceived(buffer, size, local, remote);
    if (released.full) {
      ++descriptor_.counters->reordered;
      next->OnDataReceived(released.data.data(), static_cast<uint32_t>(released.data.size()), released.local,
                           released.remote);
    }
  }

 private:
  struct Held {
    std::vector<octet> data;
    Locator_t local, remote;
    bool full = false;
  };
  bool roll(double percent) {
    if (percent <= 0) return false;
    std::lock_guard lock(mutex_);
    return roll_locked(percent);
  }
  bool roll_locked(double percent) { return percent > 0 && uniform_(rng_) * 100.0 < percent; }

  ImpairedTransportDescriptor descriptor_;
  std::mutex mutex_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::unordered_map<rtps::TransportReceiverInterface*, Held> held_;
};

}  // namespace

ImpairedTransportDescriptor::ImpairedTransportDescriptor(std::shared_ptr<rtps::UDPv4TransportDescriptor> udp,
                                                         const LinkImpairment& i)
    : rtps::ChainingTransportDescriptor(std::move(udp)), impairment(i) {}

rtps::TransportInterface* ImpairedTransportDescriptor::create_transport() const { return new ImpairedTransport(*this); }

}  // namespace confgate::dds
