// DDS Security (authentication PKI-DH, access control, AES-GCM encryption)
// for a participant, from a keystore made by `confgate security init`.
#pragma once

#include <filesystem>
#include <string>

#include <fastrtps/rtps/attributes/PropertyPolicy.h>

namespace confgate::dds {

struct SecuritySettings {
  std::filesystem::path keystore;  // empty: security off
  std::string identity;            // an enclave of the keystore (enclaves/<identity>/)
  bool enabled() const noexcept { return !keystore.empty(); }
};

/// The files one participant needs, in the SROS2 enclave layout.
struct EnclaveFiles {
  std::filesystem::path identity_ca, certificate, private_key, permissions_ca, governance, permissions;
};

EnclaveFiles enclave_files(const SecuritySettings& s);

/// Fast DDS's builtin security plugins on the given enclave. Throws
/// std::runtime_error naming the missing file and how to make it.
eprosima::fastrtps::rtps::PropertyPolicy security_properties(const SecuritySettings& s);

}  // namespace confgate::dds
