#include "confgate/dds/participant.hpp"
#include "duration.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <stdexcept>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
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

std::string local_interface_problem(const std::string& address) {
  in_addr wanted{};
  if (::inet_pton(AF_INET, address.c_str(), &wanted) != 1) return "is not an IPv4 address";
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return "";  // cannot tell: let DDS decide
  std::string present;
  bool found = false;
  for (ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    const in_addr a = reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr;
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &a, text, sizeof text);
    present += (present.empty() ? "" : ", ") + std::string(text) + " (" + i->ifa_name + ")";
    found |= a.s_addr == wanted.s_addr;
  }
  ::freeifaddrs(list);
  return found ? "" : "is not an address of this host (it has: " + present + ")";
}

using namespace eprosima::fastdds::dds;

namespace {
using detail::duration;
}  // namespace

Participant::Participant(const std::string& name, const DdsSettings& settings) {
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
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  if (settings.profiles_file.empty()) {
    discovery.leaseDuration = duration(settings.lease_duration_s);
    discovery.leaseDuration_announcementperiod = duration(settings.lease_duration_s / 4.0);
  }
  if (settings.transport != "default" && settings.transport != "udp")
    throw std::runtime_error("transport must be 'default' (UDP + shared memory) or 'udp', got '" + settings.transport +
                             "'");
  if ((settings.transport == "udp" || !settings.interfaces.empty()) &&
      (settings.profiles_file.empty() || !settings.interfaces.empty())) {
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    for (const auto& address : settings.interfaces) udp->interfaceWhiteList.push_back(address);
    qos.transport().user_transports.push_back(udp);
    if (settings.transport == "default")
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
  security_ = settings.security;
  if (security_.enabled()) {
    const eprosima::fastrtps::rtps::PropertyPolicy security = security_properties(security_);
    for (const auto& property : security.properties()) qos.properties().properties().push_back(property);
  }
  participant_ = factory->create_participant(settings.domain, qos);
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
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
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
