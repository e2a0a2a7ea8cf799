// A DDS participant configured for confgate: domain, transport, discovery,
// and a short lease so a dead peer is noticed within seconds.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>

#include "confgate/dds/diagnostics.hpp"
#include "confgate/dds/impaired_transport.hpp"
#include "confgate/dds/sample_tap.hpp"
#include "confgate/dds/security.hpp"

namespace confgate::dds {

/// steady_clock now, in seconds: the clock of RemoteWriter::discovered_at,
/// LazyXcdr2Reader::opened_at() and the nodes' timers, which compare them.
inline double steady_seconds() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// USER_DATA of a node's Cyclone DDS participant for XCDR2 writers
/// (xcdr2_reader.hpp). Its readers accept XCDR2 only, beside a Fast DDS
/// reader on the same topic that takes XCDR1: another confgate process's
/// XCDR1 writer not matching them is by design, not worth a warning.
inline constexpr std::string_view kXcdr2CompanionUserData = "confgate.role=xcdr2_companion;";

struct DdsSettings {
  int domain = 0;
  /// udp (the default): UDPv4 only, what ROS 2 and other DDS peers can
  /// reach, and on loopback the faster of the two for confgate's small
  /// messages (`confgate-bench latency` measures both); udp+shm: Fast DDS's
  /// own default transports, UDPv4 + shared memory (which Fast DDS 2.9
  /// speaks only to itself). See canonical_transport().
  std::string transport = "udp";
  /// "IP:PORT" of a Fast DDS Discovery Server (`fastdds discovery -i 0 -p PORT`)
  /// to use instead of multicast discovery; empty = multicast.
  std::string discovery_server;
  double lease_duration_s = 2.0;  // peers silent for this long are dropped (Fast DDS default: 20 s)
  /// UDP only on these interface addresses (e.g. {"127.0.0.1"} keeps all
  /// traffic on this host); empty = every interface.
  std::vector<std::string> interfaces;
  /// Fast DDS XML profiles file and the participant profile to start from
  /// (share/confgate/dds/confgate_profiles.xml ships confgate_udp_only and
  /// confgate_shm_udp). Settings above that are given explicitly apply on top.
  std::string profiles_file;
  std::string participant_profile;
  /// Fault testing: lose/reorder UDP datagrams on purpose (UDP only, no shared memory).
  LinkImpairment impairment;
  /// DDS Security from a `confgate security init` keystore; off when keystore is empty.
  SecuritySettings security;
  /// Writers offer a finite deadline (and readers request none), so that a
  /// peer's reader that requests a deadline still matches. The price: Fast
  /// DDS 2.9 restarts a deadline timer on every write, and each restart
  /// re-sorts all of the participant's timers on its event thread, which with
  /// hundreds of writers in one participant is a large share of a gate's CPU
  /// (measured in docs/measurement-log.md).
  /// false: writers offer an infinite deadline, which matches every reader
  /// that requests none (stock ROS 2's default) and no reader that requests one.
  bool offer_deadlines = true;
  /// Reliable writers ignore a reader's NACK of a sample for this long after
  /// sending it (Fast DDS's nack suppression duration; its default, 0,
  /// repairs at once). Fast DDS 2.9 starts a timer of this length after each
  /// send to a reliable reader, and each start wakes the participant's event
  /// thread to re-sort all of its timers: with hundreds of writers per
  /// participant, a longer one is measurably cheaper (a timer that is
  /// already running is not restarted), at the price of repairs that come up
  /// to this much later. Keep it below the time a sample stays in the
  /// writer's history (keep last 10 at 30 Hz: 0.33 s), or lost samples are
  /// not repaired at all (docs/measurement-log.md).
  double nack_suppression_s = 0.0;
};

/// ROS 2 topic naming: rt/<namespace>/<name>.
inline std::string ros_topic(const std::string& ns, const std::string& name) {
  return ns.empty() ? "rt/" + name : "rt/" + ns + "/" + name;
}

/// Empty when `ns` is a valid relative ROS 2 namespace ("uav1", "fleet/uav_2"):
/// tokens of letters, digits and single underscores, not starting with a
/// digit, joined by single '/'. Otherwise why not.
std::string ros_namespace_problem(const std::string& ns);

/// Empty when `address` is an IPv4 address assigned to an interface of this
/// host; otherwise why not (with the addresses it has).
std::string local_interface_problem(const std::string& address);

/// The transport's canonical name, "udp" or "udp+shm"; "default" (Fast
/// DDS's own default, the older spelling) is taken for "udp+shm". Empty for
/// anything else.
std::string canonical_transport(std::string_view name);

class DiscoveryListener;

/// Serves, beside a Fast DDS writer, the readers that accept XCDR2 only
/// (xcdr2_writer.hpp). Fast DDS 2.9 matches its XCDR1 writer with them and
/// sends, and they drop every sample; the outlet sends them XCDR2.
class Xcdr2Outlet {
 public:
  virtual ~Xcdr2Outlet() = default;
  /// Opens its writers once such a reader is discovered on the topic (a
  /// status tick's work, not a DDS thread's or the hot path's). Returns
  /// whether they are open. Never throws; a refusal is reported once.
  virtual bool open_when_needed() noexcept = 0;
  virtual bool is_open() const noexcept = 0;
  /// `payload`: the sample as the Fast DDS writer serializes it (XCDR1
  /// little endian, encapsulation header first). Never throws.
  virtual void write_xcdr1(const std::uint8_t* payload, std::size_t size) noexcept = 0;
  virtual std::uint64_t written() const noexcept = 0;  // samples sent in XCDR2
  virtual std::size_t matched_readers() const noexcept = 0;
};

class Participant {
 public:
  /// Throws std::runtime_error if Fast DDS refuses the configuration.
  Participant(const std::string& name, const DdsSettings& settings);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant& get() noexcept { return *participant_; }
  eprosima::fastdds::dds::Publisher& publisher() noexcept { return *publisher_; }
  eprosima::fastdds::dds::Subscriber& subscriber() noexcept { return *subscriber_; }
  /// Finds or creates the topic; registers the type on first use.
  eprosima::fastdds::dds::Topic& topic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);
  /// Datagram counters of the impaired link; null unless settings.impairment is active.
  const ImpairmentCounters* impairment_counters() const noexcept { return impairment_counters_.get(); }
  /// For error messages: why DDS may have refused an endpoint.
  std::string refusal_hint(const std::string& topic, const char* what) const;

  /// Every endpoint confgate creates registers here, so discovery can say why
  /// a peer's endpoint on the same topic does not match it.
  void register_endpoint(const std::string& topic, const std::string& type_name, bool is_reader, const EndpointQos& qos,
                         const eprosima::fastrtps::rtps::GUID_t& guid);
  struct LocalEndpoint {
    std::string topic;
    bool is_reader;
    eprosima::fastrtps::rtps::GUID_t guid;
  };
  /// Every endpoint registered so far, in creation order.
  std::vector<LocalEndpoint> local_endpoints() const;
  Diagnostics& diagnostics() noexcept { return diagnostics_; }
  /// XCDR2-only writers are served by Xcdr2Reader (xcdr2_reader.hpp): not a problem to report.
  /// `own_prefix`: the GUID prefix of the node's Cyclone participant, whose
  /// endpoints are ours, not peers to diagnose.
  void set_xcdr2_served(bool served, const std::array<std::uint8_t, 12>& own_prefix = {}) noexcept;
  struct RemoteWriter {
    std::array<std::uint8_t, 16> guid;
    std::string text;      // as Fast DDS prints it, with the participant's name when known
    double discovered_at;  // steady_seconds()
  };
  /// Remote writers on `topic` that offer XCDR2 only (Fast DDS cannot reach
  /// them), other confgate nodes' XCDR2 writers left out (they copy a Fast
  /// DDS writer this participant hears).
  std::vector<RemoteWriter> xcdr2_only_writers(const std::string& topic) const;
  /// Remote readers on `topic` that accept XCDR2 only (a Fast DDS writer's
  /// samples never reach them), this node's and other nodes' companions left out.
  std::vector<RemoteWriter> xcdr2_only_readers(const std::string& topic) const;
  /// The QoS each remote writer on `topic` offers, as discovered (every writer
  /// seen, a writer that left included; not this node's own).
  std::vector<EndpointQos> remote_writer_qos(const std::string& topic) const;
  using Xcdr2OutletFactory = std::function<std::unique_ptr<Xcdr2Outlet>(
      const std::string& topic, const std::string& dds_type, bool reliable, int depth)>;
  /// Every writer created after this call gets an outlet from `factory`
  /// (empty: none). The node sets it when it has a Cyclone participant.
  void set_xcdr2_outlets(Xcdr2OutletFactory factory) { xcdr2_outlets_ = std::move(factory); }
  const Xcdr2OutletFactory& xcdr2_outlets() const noexcept { return xcdr2_outlets_; }
  /// Every endpoint created after this call copies its samples to `tap` (null: none).
  void set_tap(SampleTap* tap) noexcept { tap_ = tap; }
  SampleTap* tap() const noexcept { return tap_; }

  /// A UDP port of its own for a group of readers (QosTiming::unicast_port),
  /// with the addresses to announce it on; port 0 when this participant's
  /// transports are not plain UDP (an impaired link, an XML profile).
  ///
  /// Why: Fast DDS 2.9 offers each best-effort sample that arrives on a port
  /// to every reader listening there (a stock writer does not name the
  /// reader), locking each in turn, and one thread serves each port. With
  /// every reader on the participant's one port, a gate's CPU per detection
  /// grows with its namespaces; a port per group of readers bounds it and
  /// spreads receiving over the groups' threads.
  struct ReceivePort {
    std::uint16_t port = 0;
    std::vector<std::string> addresses;
  };
  ReceivePort reserve_receive_port() const;
  /// DdsSettings::offer_deadlines.
  bool offers_deadlines() const noexcept { return offer_deadlines_; }
  /// DdsSettings::nack_suppression_s.
  double nack_suppression_s() const noexcept { return nack_suppression_s_; }

 private:
  bool offer_deadlines_ = true;
  double nack_suppression_s_ = 0.0;
  std::vector<std::string> receive_addresses_;  // empty: no ports of our own
  Diagnostics diagnostics_;
  SampleTap* tap_ = nullptr;
  Xcdr2OutletFactory xcdr2_outlets_;
  mutable std::mutex endpoints_mutex_;
  std::vector<LocalEndpoint> endpoints_;
  std::unique_ptr<DiscoveryListener> listener_;
  std::shared_ptr<ImpairmentCounters> impairment_counters_;
  SecuritySettings security_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
};

}  // namespace confgate::dds
