#include "confgate/dds/participant.hpp"
#include "duration.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace confgate::dds {

std::string ros_namespace_problem(const std::string& ns) {
  if (ns.empty()) return "is empty";
  if (ns.size() > 200) return "is longer than 200 characters";
  if (ns.front() == '/' || ns.back() == '/') return "must not start or end with '/' (confgate namespaces are relative)";
  std::size_t token_start = 0;
  for (std::size_t i = 0; i <= ns.size(); ++i) {
    if (i == ns.size() || ns[i] == '/') {
      if (i == token_start) return "has an empty token ('//')";
      if (ns[token_start] >= '0' && ns[token_start] <= '9') return "has a token starting with a digit";
      token_start = i + 1;
      continue;
    }
    const char c = ns[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return std::string("contains '") + c + "': ROS 2 names take letters, digits, '_' and '/'";
    if (c == '_' && i > 0 && ns[i - 1] == '_')
      return "contains '__' (repeated underscores are reserved in ROS 2 names)";
  }
  return "";
}

namespace {
struct Ipv4Interface {
  std::string name, address;
  in_addr_t raw = 0;  // network byte order
  bool up = false;
};

// The host's IPv4 interfaces, down ones too; nullopt when the host cannot tell.
std::optional<std::vector<Ipv4Interface>> ipv4_interfaces() {
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return std::nullopt;
  std::vector<Ipv4Interface> out;
  for (ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    const in_addr a = reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr;
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &a, text, sizeof text);
    out.push_back({i->ifa_name ? i->ifa_name : "", text, a.s_addr, (i->ifa_flags & IFF_UP) != 0});
  }
  ::freeifaddrs(list);
  return out;
}

// IPv4 addresses of the interfaces that are up (loopback too), each once.
std::vector<std::string> local_ipv4_addresses() {
  std::vector<std::string> out;
  for (const auto& i : ipv4_interfaces().value_or(std::vector<Ipv4Interface>{}))
    if (i.up && std::find(out.begin(), out.end(), i.address) == out.end()) out.push_back(i.address);
  return out;
}
}  // namespace

std::string canonical_transport(std::string_view name) {
  if (name == "udp") return "udp";
  if (name == "udp+shm" || name == "default") return "udp+shm";
  return "";
}

std::string local_interface_problem(const std::string& address) {
  in_addr wanted{};
  if (::inet_pton(AF_INET, address.c_str(), &wanted) != 1) return "is not an IPv4 address";
  const auto interfaces = ipv4_interfaces();
  if (!interfaces) return "";  // cannot tell: let DDS decide
  std::string present;
  bool found = false;
  for (const auto& i : *interfaces) {
    present += (present.empty() ? "" : ", ") + i.address + " (" + i.name + ")";
    found |= i.raw == wanted.s_addr;
  }
  return found ? "" : "is not an address of this host (it has: " + present + ")";
}

Participant::ReceivePort Participant::reserve_receive_port() const {
  ReceivePort r;
  if (receive_addresses_.empty()) return r;
  // The kernel picks a free port; Fast DDS opens it a moment later (and the
  // reader falls back to the participant's port should another process win).
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return r;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  socklen_t length = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length) == 0)
    r.port = ntohs(a.sin_port);
  ::close(fd);
  if (r.port != 0) r.addresses = receive_addresses_;
  return r;
}

using namespace eprosima::fastdds::dds;

namespace {
using detail::duration;

double seconds_of(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite) return std::numeric_limits<double>::infinity();
  return d.seconds + d.nanosec * 1e-9;
}

template <typename RtpsQos>
EndpointQos summary(const RtpsQos& q) {
  EndpointQos e;
  e.reliable = q.m_reliability.kind == RELIABLE_RELIABILITY_QOS;
  e.durability = static_cast<int>(q.m_durability.kind);
  e.deadline_s = seconds_of(q.m_deadline.period);
  e.liveliness = static_cast<int>(q.m_liveliness.kind);
  e.lease_s = seconds_of(q.m_liveliness.lease_duration);
  e.exclusive_ownership = q.m_ownership.kind == EXCLUSIVE_OWNERSHIP_QOS;
  for (auto r : q.representation.m_value) e.representations.push_back(static_cast<std::int16_t>(r));
  return e;
}

template <typename Guid>
std::string text_of(const Guid& g) {
  std::ostringstream o;
  o << g;
  return o.str();
}
}  // namespace

// Discovery data of every remote endpoint, checked against ours on its topic.
class DiscoveryListener : public DomainParticipantListener {
 public:
  explicit DiscoveryListener(Diagnostics& d) : diagnostics_(d) {}

  void add_local(const std::string& topic, const std::string& type, bool is_reader, const EndpointQos& qos) {
    std::vector<Remote> known;
    {
      std::lock_guard lock(mutex_);
      local_.push_back({topic, type, is_reader, qos});
      known = remote_;
    }
    // Peers discovered before this endpoint existed.
    for (const Remote& r : known)
      if (r.topic == topic) check(r.topic, r.type, r.is_reader, r.qos, r.guid, false);
  }

  void on_participant_discovery(DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    try {
      std::lock_guard lock(mutex_);
      const std::string prefix = text_of(info.info.m_guid.guidPrefix);
      names_[prefix] = info.info.m_participantName.to_string();
      const auto& user_data = info.info.m_userData.data_vec();
      if (std::string_view(reinterpret_cast<const char*>(user_data.data()), user_data.size()) ==
          kXcdr2CompanionUserData)
        xcdr2_companions_.insert(prefix);
    } catch (...) {
    }
  }
  void on_subscriber_discovery(DomainParticipant*, eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::REMOVED_READER) {
      forget_endpoint(info.info.guid());
      return;
    }
    check(info.info.topicName().to_string(), info.info.typeName().to_string(), true, summary(info.info.m_qos),
          info.info.guid());
  }
  void on_publisher_discovery(DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER) {
      forget_endpoint(info.info.guid());
      return;
    }
    check(info.info.topicName().to_string(), info.info.typeName().to_string(), false, summary(info.info.m_qos),
          info.info.guid());
  }

 private:
  struct Local {
    std::string topic, type;
    bool is_reader;
    EndpointQos qos;
  };

  // What an incompatible policy does on the wire. Fast DDS 2.9 ignores
  // DATA_REPRESENTATION when matching: it pairs our XCDR1 writer with an
  // XCDR2-only reader and sends, and that reader drops every sample.
  static const char* consequence_of(const std::string& policy, bool ours_is_reader) noexcept {
    if (policy == "DATA_REPRESENTATION" && !ours_is_reader)
      return "Fast DDS 2.9 matches them regardless and sends, but the peer drops every sample (let the peer's "
             "reader accept XCDR1, as ROS 2 readers do)";
    return "the endpoints do not match";
  }

  // DDS thread: never throws.
  void check(const std::string& topic, const std::string& type, bool remote_is_reader, const EndpointQos& remote,
             const eprosima::fastrtps::rtps::GUID_t& guid, bool remember = true) noexcept {
    try {
      std::vector<std::string> problems;
      {
        std::lock_guard lock(mutex_);
        if (remember) remote_.push_back({topic, type, remote_is_reader, remote, guid});
        if (std::memcmp(guid.guidPrefix.value, own_prefix_.data(), 12) == 0) return;  // the node's Cyclone readers
        const std::string prefix = text_of(guid.guidPrefix);
        const auto name = names_.find(prefix);
        const std::string peer = "peer " + text_of(guid) +
                                 (name != names_.end() && !name->second.empty() ? " ('" + name->second + "')" : "");
        for (const Local& l : local_) {
          if (l.topic != topic || l.is_reader == remote_is_reader) continue;
          const char* ours = l.is_reader ? "our reader" : "our writer";
          const char* theirs = remote_is_reader ? "reads" : "writes";
          if (l.type != type) {
            problems.push_back("type mismatch on " + topic + ": " + peer + " " + theirs + " " + type + ", " + ours +
                               " uses " + l.type + " (no match; check the message package and version)");
            continue;
          }
          // Fast DDS 2.9 leaves DATA_REPRESENTATION out of its discovery data, so a
          // peer takes our readers for XCDR1-only and an XCDR2 writer never sends,
          // although Fast DDS reports the writer matched.
          // A writer sends in the first representation it offers; a reader takes any it lists.
          const auto& reps = remote.representations;
          const bool xcdr2_only =
              !reps.empty() &&
              (remote_is_reader ? std::find(reps.begin(), reps.end(), 0) == reps.end() : reps.front() == 2);
          // Another node's companion copies a Fast DDS endpoint we hear or serve already.
          const bool from_companion = xcdr2_companions_.count(prefix) != 0;
          if (xcdr2_only && !from_companion) {
            RemoteXcdr2 w;
            std::memcpy(w.writer.guid.data(), guid.guidPrefix.value, 12);
            std::memcpy(w.writer.guid.data() + 12, guid.entityId.value, 4);
            w.writer.text = peer;
            w.writer.discovered_at = steady_seconds();
            w.topic = topic;
            w.is_reader = remote_is_reader;
            if (std::none_of(xcdr2_endpoints_.begin(), xcdr2_endpoints_.end(),
                             [&](const RemoteXcdr2& e) { return e.writer.guid == w.writer.guid && e.topic == topic; }))
              xcdr2_endpoints_.push_back(w);
          }
          if (l.is_reader && !xcdr2_served && xcdr2_only)
            problems.push_back("unreachable writer on " + topic + ": " + peer +
                               " writes XCDR2 only; Fast DDS 2.9 cannot announce that our reader accepts XCDR2, so "
                               "the peer will not send (configure its writer for XCDR1, as ROS 2's rmw "
                               "implementations do; confgate decodes either)");
          const auto policies =
              l.is_reader ? incompatible_policies(remote, l.qos) : incompatible_policies(l.qos, remote);
          const bool companion = remote_is_reader && xcdr2_companions_.count(prefix) != 0;
          // An XCDR2-only reader is served by the writer's Xcdr2Outlet when the node has one.
          const bool outlet = !l.is_reader && xcdr2_served;
          for (const auto& policy : policies)
            if (!((companion || outlet) && policy == "DATA_REPRESENTATION"))  // kXcdr2CompanionUserData
              problems.push_back(
                  std::string("incompatible QoS on ") + topic + ": " + peer +
                  (l.is_reader ? " offers less than our reader requests" : " requests more than our writer offers") +
                  " (policy " + policy + "); " + consequence_of(policy, l.is_reader));
        }
      }
      for (const auto& p : problems) diagnostics_.report(topic, p);
    } catch (...) {
    }
  }

  struct Remote {
    std::string topic, type;
    bool is_reader;
    EndpointQos qos;
    eprosima::fastrtps::rtps::GUID_t guid;
  };

  Diagnostics& diagnostics_;

 public:
  std::atomic<bool> xcdr2_served{false};

 private:
  std::mutex mutex_;
  std::vector<Local> local_;
  std::vector<Remote> remote_;  // bounded by the peers' endpoints

 public:
  struct RemoteXcdr2 {
    std::string topic;
    Participant::RemoteWriter writer;  // a reader's too
    bool is_reader = false;
  };
  void set_own_prefix(const std::array<std::uint8_t, 12>& p) noexcept {
    std::lock_guard lock(mutex_);
    own_prefix_ = p;
  }
  void forget_endpoint(const eprosima::fastrtps::rtps::GUID_t& guid) noexcept {
    std::lock_guard lock(mutex_);
    std::array<std::uint8_t, 16> g{};
    std::memcpy(g.data(), guid.guidPrefix.value, 12);
    std::memcpy(g.data() + 12, guid.entityId.value, 4);
    xcdr2_endpoints_.erase(std::remove_if(xcdr2_endpoints_.begin(), xcdr2_endpoints_.end(),
                                          [&](const RemoteXcdr2& w) { return w.writer.guid == g; }),
                           xcdr2_endpoints_.end());
  }
  std::vector<EndpointQos> remote_writer_qos(const std::string& topic) {
    std::lock_guard lock(mutex_);
    std::vector<EndpointQos> out;
    std::set<std::string> seen;
    for (const Remote& r : remote_) {
      if (r.is_reader || r.topic != topic || std::memcmp(r.guid.guidPrefix.value, own_prefix_.data(), 12) == 0)
        continue;
      if (xcdr2_companions_.count(text_of(r.guid.guidPrefix)) != 0) continue;  // copies of a Fast DDS writer
      if (seen.insert(text_of(r.guid)).second) out.push_back(r.qos);
    }
    return out;
  }
  std::vector<Participant::RemoteWriter> xcdr2_endpoints(const std::string& topic, bool readers) {
    std::lock_guard lock(mutex_);
    std::vector<Participant::RemoteWriter> out;
    for (const auto& w : xcdr2_endpoints_)
      if (w.topic == topic && w.is_reader == readers) out.push_back(w.writer);
    return out;
  }

 private:
  std::vector<RemoteXcdr2> xcdr2_endpoints_;
  std::array<std::uint8_t, 12> own_prefix_{};
  std::map<std::string, std::string> names_;
  std::set<std::string> xcdr2_companions_;  // prefixes of other nodes' XCDR2 participants
};

Participant::Participant(const std::string& name, const DdsSettings& settings)
    : offer_deadlines_(settings.offer_deadlines), nack_suppression_s_(settings.nack_suppression_s) {
  DomainParticipantQos qos = PARTICIPANT_QOS_DEFAULT;
  auto* factory = DomainParticipantFactory::get_instance();
  if (!settings.profiles_file.empty()) {
    // Profiles load only when asked: load the file before looking one up.
    if (factory->load_XML_profiles_file(settings.profiles_file) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("cannot load Fast DDS XML profiles from " + settings.profiles_file +
                               " (missing or not valid Fast DDS XML)");
    if (settings.participant_profile.empty() ||
        factory->get_participant_qos_from_profile(settings.participant_profile, qos) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("no participant profile '" + settings.participant_profile + "' in " +
                               settings.profiles_file);
  }
  qos.name(name);
  // What rmw implementations announce (Humble and later): a ROS 2 tool then
  // takes this participant for one of its own (see ros_graph.hpp).
  const std::string enclave = "enclave=/;";
  qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(enclave.begin(), enclave.end()));
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  if (settings.profiles_file.empty()) {
    discovery.leaseDuration = duration(settings.lease_duration_s);
    discovery.leaseDuration_announcementperiod = duration(settings.lease_duration_s / 4.0);
  }
  const std::string transport = canonical_transport(settings.transport);
  if (transport.empty())
    throw std::runtime_error("transport must be 'udp' or 'udp+shm' (UDP + shared memory), got '" + settings.transport +
                             "'");
  if ((transport == "udp" || !settings.interfaces.empty()) &&
      (settings.profiles_file.empty() || !settings.interfaces.empty())) {
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    for (const auto& address : settings.interfaces) udp->interfaceWhiteList.push_back(address);
    qos.transport().user_transports.push_back(udp);
    if (transport == "udp+shm")
      qos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  }
  if (settings.impairment.active()) {
    if (!(settings.impairment.loss_percent >= 0 && settings.impairment.loss_percent < 100 &&
          settings.impairment.reorder_percent >= 0 && settings.impairment.reorder_percent <= 100))
      throw std::runtime_error("impairment: loss_percent must be in [0, 100) and reorder_percent in [0, 100]");
    // Shared memory would bypass the lossy link: UDP only, through the impairment.
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    for (const auto& address : settings.interfaces) udp->interfaceWhiteList.push_back(address);
    auto impaired = std::make_shared<ImpairedTransportDescriptor>(udp, settings.impairment);
    impairment_counters_ = impaired->counters;
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.clear();
    qos.transport().user_transports.push_back(impaired);
  }
  if (!settings.discovery_server.empty()) {
    const auto colon = settings.discovery_server.rfind(':');
    if (colon == std::string::npos)
      throw std::runtime_error("discovery_server must be IP:PORT, got '" + settings.discovery_server + "'");
    eprosima::fastrtps::rtps::RemoteServerAttributes server;
    // GUID prefix of `fastdds discovery -i 0`.
    server.ReadguidPrefix("44.53.00.5f.45.50.52.4f.53.49.4d.41");
    eprosima::fastrtps::rtps::Locator_t locator;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, settings.discovery_server.substr(0, colon));
    locator.port = static_cast<std::uint32_t>(std::stoul(settings.discovery_server.substr(colon + 1)));
    server.metatrafficUnicastLocatorList.push_back(locator);
    discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    discovery.m_DiscoveryServers.push_back(server);
  }
  // Ports of our own only over plain UDP (the impaired link and XML profiles bring their own transports).
  if (!settings.impairment.active() && settings.profiles_file.empty())
    receive_addresses_ = settings.interfaces.empty() ? local_ipv4_addresses() : settings.interfaces;
  security_ = settings.security;
  if (security_.enabled()) {
    const eprosima::fastrtps::rtps::PropertyPolicy security = security_properties(security_);
    for (const auto& property : security.properties()) qos.properties().properties().push_back(property);
  }
  listener_ = std::make_unique<DiscoveryListener>(diagnostics_);
  // Only discovery callbacks: every other status goes to the endpoints' own listeners.
  participant_ = factory->create_participant(settings.domain, qos, listener_.get(), StatusMask::none());
  if (participant_ == nullptr)
    throw std::runtime_error(
        "Fast DDS refused to create participant '" + name + "' on domain " + std::to_string(settings.domain) +
        (security_.enabled() ? " (DDS Security: check that the identity's certificate, key and signed "
                               "documents in " +
                                   enclave_files(security_).certificate.parent_path().string() +
                                   " belong to one keystore, are valid now and allow this domain)"
                             : ""));
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create DDS publisher/subscriber");
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void Participant::register_endpoint(const std::string& topic, const std::string& type_name, bool is_reader,
                                    const EndpointQos& qos, const eprosima::fastrtps::rtps::GUID_t& guid) {
  {
    std::lock_guard lock(endpoints_mutex_);
    endpoints_.push_back({topic, is_reader, guid});
  }
  listener_->add_local(topic, type_name, is_reader, qos);
}

void Participant::set_xcdr2_served(bool served, const std::array<std::uint8_t, 12>& own_prefix) noexcept {
  listener_->set_own_prefix(own_prefix);
  listener_->xcdr2_served = served;
  diagnostics_.local_xcdr2_readers = served;
}

std::vector<Participant::RemoteWriter> Participant::xcdr2_only_writers(const std::string& topic) const {
  return listener_->xcdr2_endpoints(topic, false);
}

std::vector<EndpointQos> Participant::remote_writer_qos(const std::string& topic) const {
  return listener_->remote_writer_qos(topic);
}

std::vector<Participant::RemoteWriter> Participant::xcdr2_only_readers(const std::string& topic) const {
  return listener_->xcdr2_endpoints(topic, true);
}

std::vector<Participant::LocalEndpoint> Participant::local_endpoints() const {
  std::lock_guard lock(endpoints_mutex_);
  return endpoints_;
}

std::string Participant::refusal_hint(const std::string& topic, const char* what) const {
  if (!security_.enabled()) return "";
  return ": DDS access control refused it; the permissions of identity '" + security_.identity + "' (keystore " +
         security_.keystore.string() + ") do not allow " + what + " " + topic;
}

Topic& Participant::topic(const std::string& name, TypeSupport type) {
  if (TopicDescription* existing = participant_->lookup_topicdescription(name)) return *static_cast<Topic*>(existing);
  if (participant_->find_type(type.get_type_name()).empty()) type.register_type(participant_);
  Topic* t = participant_->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("cannot create DDS topic " + name);
  return *t;
}

}  // namespace confgate::dds
