#include "confgate/dds/xcdr2_writer.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstring>
#include <stdexcept>

namespace confgate::dds {

Xcdr2Writer::Xcdr2Writer(Xcdr2Participant& p, const std::string& topic, const std::string& dds_type, bool reliable,
                         int depth) {
  const auto types = xcdr2_descriptors(dds_type);
  dds_qos_t* q = xcdr2_endpoint_qos(reliable, depth);
  // Marks it as a copy (CompanionWriterFilter): confgate's own XCDR2 readers drop its samples.
  dds_qset_userdata(q, kXcdr2CompanionUserData.data(), kXcdr2CompanionUserData.size());
  std::string error;
  for (std::size_t i = 0; i < types.size() && error.empty(); ++i) {
    dds_entity_t t = 0;
    try {
      t = create_xcdr2_topic(p, topic, types[i]);
    } catch (const std::runtime_error& e) {
      error = e.what();
      break;
    }
    typed_[i].type = types[i];
    typed_[i].writer = dds_create_writer(p.get(), t, q, nullptr);
    if (typed_[i].writer < 0) {
      error = "Cyclone DDS refused the XCDR2 writer on " + topic + ": " + dds_strretcode(-typed_[i].writer);
      typed_[i].writer = 0;
      break;
    }
    if (i == 0) typed_[i].sample = dds_alloc(types[i]->m_size);
  }
  dds_delete_qos(q);
  if (!error.empty()) {
    release();
    throw std::runtime_error(error);
  }
}

Xcdr2Writer::~Xcdr2Writer() { release(); }

void Xcdr2Writer::release() noexcept {
  for (Typed& t : typed_) {
    if (t.writer > 0) dds_delete(t.writer);
    t.writer = 0;
    if (t.sample != nullptr) dds_sample_free(t.sample, t.type, DDS_FREE_ALL);
    t.sample = nullptr;
  }
}

std::size_t Xcdr2Writer::matched_readers() const noexcept {
  std::size_t n = 0;
  for (const Typed& t : typed_) {
    dds_publication_matched_status_t status;
    if (t.writer > 0 && dds_get_publication_matched_status(t.writer, &status) == DDS_RETCODE_OK)
      n += status.current_count;
  }
  return n;
}

std::size_t Xcdr2Writer::write_xcdr1(const std::uint8_t* payload, std::size_t size) noexcept {
  // Only classic CDR, little endian, as Fast DDS serializes on this host.
  if (size < 4 || size > UINT32_MAX || payload[0] != 0x00 || payload[1] != 0x01) return 0;
  std::lock_guard lock(mutex_);
  std::array<bool, 2> wanted{};
  for (std::size_t i = 0; i < typed_.size(); ++i) {
    dds_publication_matched_status_t status;
    wanted[i] = typed_[i].writer > 0 &&
                dds_get_publication_matched_status(typed_[i].writer, &status) == DDS_RETCODE_OK &&
                status.current_count > 0;
  }
  if (!wanted[0] && !wanted[1]) return 0;
  try {
    scratch_.assign(payload + 4, payload + size);  // normalizing writes in place
  } catch (...) {
    return 0;
  }
  // Decoded by the final type: Cyclone reads XCDR1 for final types only, and
  // both types have the same C layout (one IDL, only the extensibility differs).
  const Typed& final_type = typed_[0];
  const auto body = static_cast<std::uint32_t>(scratch_.size());
  std::uint32_t offset = 0;
  // Checks every length against the buffer before the read trusts it.
  if (dds_stream_normalize_data(scratch_.data(), &offset, body, false, CDR_ENC_VERSION_1, final_type.type->m_ops) ==
      nullptr)
    return 0;
  dds_istream_t in;
  dds_istream_init(&in, body, scratch_.data(), CDR_ENC_VERSION_1);
  (void)dds_stream_read(&in, static_cast<char*>(final_type.sample), final_type.type->m_ops);
  dds_istream_fini(&in);
  std::size_t written = 0;
  for (std::size_t i = 0; i < typed_.size(); ++i)
    if (wanted[i] && dds_write(typed_[i].writer, final_type.sample) == DDS_RETCODE_OK) ++written;
  return written;
}

bool LazyXcdr2Outlet::open_when_needed() noexcept {
  if (is_open() || refused_ || fast_dds_.xcdr2_only_readers(topic_).empty()) return is_open();
  try {
    writer_ = std::make_unique<Xcdr2Writer>(xcdr2_, topic_, dds_type_, reliable_, depth_);
    open_.store(true, std::memory_order_release);
  } catch (const std::exception& e) {
    refused_ = true;
    try {
      fast_dds_.diagnostics().report(topic_, "cannot serve XCDR2-only readers on " + topic_ + ": " + e.what());
    } catch (...) {
    }
  }
  return is_open();
}

void LazyXcdr2Outlet::write_xcdr1(const std::uint8_t* payload, std::size_t size) noexcept {
  if (is_open()) written_ += writer_->write_xcdr1(payload, size);
}

Participant::Xcdr2OutletFactory xcdr2_outlets(Participant& fast_dds, Xcdr2Participant& xcdr2) {
  return [&fast_dds, &xcdr2](const std::string& topic, const std::string& dds_type, bool reliable,
                             int depth) -> std::unique_ptr<Xcdr2Outlet> {
    return std::make_unique<LazyXcdr2Outlet>(fast_dds, xcdr2, topic, dds_type, reliable, depth);
  };
}

}  // namespace confgate::dds
