#include "confgate/dds/xcdr2_reader.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <cstring>
#include <stdexcept>

namespace confgate::dds {

Xcdr2Participant::Xcdr2Participant(const std::string& name, const DdsSettings& settings) {
  // The node's interfaces; multicast forced on (Cyclone disables it on
  // loopback, where Fast DDS still discovers by multicast).
  std::string config;
  if (!settings.interfaces.empty()) {
    config = "<CycloneDDS><Domain id=\"any\"><General><Interfaces>";
    for (const auto& a : settings.interfaces) config += "<NetworkInterface address=\"" + a + "\" multicast=\"true\"/>";
    config += "</Interfaces></General></Domain></CycloneDDS>";
  }
  const auto domain = static_cast<dds_domainid_t>(settings.domain);
  domain_ = dds_create_domain(domain, config.empty() ? nullptr : config.c_str());
  // A domain already created in this process (a second node) is reused.
  if (domain_ < 0 && domain_ != DDS_RETCODE_PRECONDITION_NOT_MET)
    throw std::runtime_error("Cyclone DDS refused domain " + std::to_string(settings.domain) +
                             " for the XCDR2 readers: " + dds_strretcode(-domain_));
  dds_qos_t* q = dds_create_qos();
  dds_qset_entity_name(q, (name + "_xcdr2").c_str());
  dds_qset_userdata(q, kXcdr2CompanionUserData.data(), kXcdr2CompanionUserData.size());
  participant_ = dds_create_participant(domain, q, nullptr);
  dds_delete_qos(q);
  if (participant_ < 0)
    throw std::runtime_error(std::string("Cyclone DDS refused the XCDR2 participant: ") +
                             dds_strretcode(-participant_));
}

std::array<std::uint8_t, 12> Xcdr2Participant::guid_prefix() const noexcept {
  std::array<std::uint8_t, 12> p{};
  dds_guid_t g;
  if (dds_get_guid(participant_, &g) == DDS_RETCODE_OK) std::memcpy(p.data(), g.v, 12);
  return p;
}

Xcdr2Participant::~Xcdr2Participant() {
  dds_delete(participant_);
  if (domain_ > 0) dds_delete(domain_);
}

dds_entity_t create_xcdr2_reader(Xcdr2Participant& p, const std::string& topic, const std::string& dds_type,
                                 bool reliable, int depth, dds_listener_t* listener) {
  const dds_topic_descriptor_t* desc = confgate_cyclone_type(dds_type.c_str());
  if (desc == nullptr) throw std::runtime_error("no Cyclone DDS type for " + dds_type);
  const dds_entity_t t = dds_create_topic(p.get(), desc, topic.c_str(), nullptr, nullptr);
  if (t < 0) throw std::runtime_error("Cyclone DDS refused topic " + topic + ": " + dds_strretcode(-t));
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  const dds_data_representation_id_t xcdr2_only[1] = {DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(q, 1, xcdr2_only);
  const dds_entity_t r = dds_create_reader(p.get(), t, q, listener);
  dds_delete_qos(q);
  if (r < 0) throw std::runtime_error("Cyclone DDS refused the XCDR2 reader on " + topic + ": " + dds_strretcode(-r));
  return r;
}

std::vector<Guid16> matched_xcdr2_writers(dds_entity_t reader) {
  std::vector<Guid16> out;
  dds_instance_handle_t handles[64];
  const dds_return_t n = dds_get_matched_publications(reader, handles, 64);
  for (dds_return_t i = 0; i < n && i < 64; ++i) {
    dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, handles[i]);
    if (e == nullptr) continue;
    Guid16 g;
    std::memcpy(g.data(), e->key.v, 16);
    out.push_back(g);
    dds_builtintopic_free_endpoint(e);
  }
  return out;
}

void take_xcdr2_payloads(dds_entity_t reader, std::vector<std::uint8_t>& scratch,
                         const std::function<void(const std::uint8_t*, std::size_t)>& on_payload) noexcept {
  for (;;) {
    ddsi_serdata* data = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader, &data, 1, &info, DDS_ANY_STATE) != 1) return;
    try {
      if (info.valid_data) {
        const std::uint32_t size = ddsi_serdata_size(data);
        scratch.resize(size);  // grows to the largest sample, then stays
        ddsi_serdata_to_ser(data, 0, size, scratch.data());
        on_payload(scratch.data(), size);
      }
    } catch (...) {
    }
    ddsi_serdata_unref(data);
  }
}

}  // namespace confgate::dds
