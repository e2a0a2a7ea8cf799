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

std::array<const dds_topic_descriptor_t*, 2> xcdr2_descriptors(const std::string& dds_type) {
  const std::array<const dds_topic_descriptor_t*, 2> types{confgate_cyclone_type(dds_type.c_str()),
                                                           confgate_cyclone_type_appendable(dds_type.c_str())};
  if (types[0] == nullptr || types[1] == nullptr) throw std::runtime_error("no Cyclone DDS type for " + dds_type);
  return types;
}

dds_entity_t create_xcdr2_topic(Xcdr2Participant& p, const std::string& topic, const dds_topic_descriptor_t* desc) {
  // The same representation on every topic of the participant: Cyclone lets
  // the final and the appendable type share a topic name only when the
  // topics' QoS agree, and by default they differ (XCDR1 + 2, XCDR2).
  dds_qos_t* q = dds_create_qos();
  const dds_data_representation_id_t xcdr2_only[1] = {DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(q, 1, xcdr2_only);
  const dds_entity_t t = dds_create_topic(p.get(), desc, topic.c_str(), q, nullptr);
  dds_delete_qos(q);
  if (t < 0) throw std::runtime_error("Cyclone DDS refused topic " + topic + ": " + dds_strretcode(-t));
  return t;
}

dds_qos_t* xcdr2_endpoint_qos(bool reliable, int depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  const dds_data_representation_id_t xcdr2_only[1] = {DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(q, 1, xcdr2_only);
  return q;
}

dds_entity_t create_xcdr2_reader(Xcdr2Participant& p, const std::string& topic, const dds_topic_descriptor_t* desc,
                                 bool reliable, int depth, dds_listener_t* listener) {
  const dds_entity_t t = create_xcdr2_topic(p, topic, desc);
  dds_qos_t* q = xcdr2_endpoint_qos(reliable, depth);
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

bool CompanionWriterFilter::is_companion(dds_entity_t reader, dds_instance_handle_t publication) noexcept {
  for (std::size_t i = 0; i < count_; ++i)
    if (known_[i].first == publication) return known_[i].second;
  bool companion = false;
  if (dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, publication)) {
    void* value = nullptr;
    std::size_t size = 0;
    if (e->qos != nullptr && dds_qget_userdata(e->qos, &value, &size) && value != nullptr)
      companion = std::string_view(static_cast<const char*>(value), size) == kXcdr2CompanionUserData;
    dds_free(value);
    dds_builtintopic_free_endpoint(e);
  }
  if (count_ < known_.size()) known_[count_++] = {publication, companion};
  return companion;
}

void take_xcdr2_payloads(dds_entity_t reader, std::vector<std::uint8_t>& scratch, CompanionWriterFilter& filter,
                         const std::function<void(const std::uint8_t*, std::size_t)>& on_payload) noexcept {
  for (;;) {
    ddsi_serdata* data = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader, &data, 1, &info, DDS_ANY_STATE) != 1) return;
    try {
      if (info.valid_data && !filter.is_companion(reader, info.publication_handle)) {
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
