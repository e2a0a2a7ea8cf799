#include "minimal_ping_pong.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "confgate/dds/participant.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "bench_processes.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"

namespace confgate::bench {
namespace {
using namespace eprosima::fastdds::dds;
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;
using confgate_msgs::msg::HeadingCommand;
using confgate_msgs::msg::HeadingCommandPubSubType;

// One participant with a detections topic and a commands topic; the caller
// makes the reader and writer.
struct Endpoints {
  DomainParticipant* participant = nullptr;
  Publisher* publisher = nullptr;
  Subscriber* subscriber = nullptr;
  Topic* detections = nullptr;
  Topic* commands = nullptr;

  Endpoints(int domain, const std::string& transport) {
    DomainParticipantQos qos = PARTICIPANT_QOS_DEFAULT;
    // Loopback only, as the confgate side of the bench.
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
    if (dds::canonical_transport(transport) == "udp+shm")
      qos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    participant = DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    if (!participant) throw std::runtime_error("minimal ping-pong: no participant");
    TypeSupport d(new DetectionPubSubType()), c(new HeadingCommandPubSubType());
    d.register_type(participant);
    c.register_type(participant);
    publisher = participant->create_publisher(PUBLISHER_QOS_DEFAULT);
    subscriber = participant->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    detections = participant->create_topic("rt/bench/detections", d.get_type_name(), TOPIC_QOS_DEFAULT);
    commands = participant->create_topic("rt/bench/heading_command", c.get_type_name(), TOPIC_QOS_DEFAULT);
  }
  ~Endpoints() {
    participant->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  // Per hop: best effort keep last 5 out, reliable keep last 10 back, volatile.
  template <typename Qos>
  static Qos per_hop(Qos q, bool reliable) {
    q.reliability().kind = reliable ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = reliable ? 10 : 5;
    q.durability().kind = VOLATILE_DURABILITY_QOS;
    return q;
  }
  static DataWriterQos writer(bool reliable) { return per_hop(DATAWRITER_QOS_DEFAULT, reliable); }
  static DataReaderQos reader(bool reliable) { return per_hop(DATAREADER_QOS_DEFAULT, reliable); }
};

std::atomic<bool> g_stop{false};
extern "C" void on_minimal_echo_signal(int) { g_stop = true; }

class EchoListener : public DataReaderListener {
 public:
  explicit EchoListener(DataWriter* out) : out_(out) {
    // The payload a gate sends: two proxy names and values, the policy name.
    c_.stream_id("bench");
    c_.header().frame_id("bench/base_link");
    c_.proxy_names({"area", "stability"});
    c_.proxy_values({0.05, 0.1});
    c_.policy("confgate/BoundedBlendHold");
  }
  void on_data_available(DataReader* reader) override {
    SampleInfo info;
    while (reader->take_next_sample(&d_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      c_.header().stamp(d_.header().stamp());
      c_.sequence_number(d_.sequence_number());
      c_.heading(d_.prediction());
      c_.prediction(d_.prediction());
      out_->write(&c_);
    }
  }

 private:
  DataWriter* out_;
  Detection d_;
  HeadingCommand c_;
};
}  // namespace

void run_minimal_echo(int domain, const std::string& transport) {
  std::signal(SIGTERM, on_minimal_echo_signal);
  std::signal(SIGINT, on_minimal_echo_signal);
  Endpoints e(domain, transport);
  DataWriter* out = e.publisher->create_datawriter(e.commands, Endpoints::writer(true));
  EchoListener listener(out);
  DataReader* in = e.subscriber->create_datareader(e.detections, Endpoints::reader(false), &listener);
  if (!out || !in) throw std::runtime_error("minimal echo: no endpoints");
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  in->set_listener(nullptr);
}

struct MinimalPinger::Impl : DataReaderListener {
  Endpoints e;
  DataWriter* out = nullptr;
  DataReader* in = nullptr;
  std::mutex m;
  std::condition_variable cv;
  std::uint64_t waiting = 0;
  bool got = false;
  Detection d;
  HeadingCommand c;

  Impl(int domain, const std::string& transport) : e(domain, transport) {
    out = e.publisher->create_datawriter(e.detections, Endpoints::writer(false));
    in = e.subscriber->create_datareader(e.commands, Endpoints::reader(true), this);
    if (!out || !in) throw std::runtime_error("minimal pinger: no endpoints");
  }
  ~Impl() override { in->set_listener(nullptr); }
  void on_data_available(DataReader* reader) override {
    SampleInfo info;
    while (reader->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(m);
      if (c.sequence_number() != waiting) continue;
      got = true;
      cv.notify_one();
    }
  }
};

MinimalPinger::MinimalPinger(int domain, const std::string& transport)
    : impl_(std::make_unique<Impl>(domain, transport)) {}
MinimalPinger::~MinimalPinger() = default;

bool MinimalPinger::matched() const {
  PublicationMatchedStatus s;
  impl_->out->get_publication_matched_status(s);
  return s.current_count > 0;
}

double MinimalPinger::once(std::uint64_t seq) {
  Impl& i = *impl_;
  fill_detection(i.d, "bench", seq);
  std::unique_lock lock(i.m);
  i.waiting = seq;
  i.got = false;
  const auto t0 = std::chrono::steady_clock::now();
  i.out->write(&i.d);
  if (!i.cv.wait_for(lock, std::chrono::milliseconds(200), [&] { return i.got; })) return std::nan("");
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace confgate::bench
