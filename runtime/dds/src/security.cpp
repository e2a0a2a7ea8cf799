#include "confgate/dds/security.hpp"

#include <stdexcept>

namespace confgate::dds {
namespace fs = std::filesystem;

EnclaveFiles enclave_files(const SecuritySettings& s) {
  const fs::path e = fs::absolute(s.keystore) / "enclaves" / s.identity;
  return {e / "identity_ca.cert.pem",    e / "cert.pem",       e / "key.pem",
          e / "permissions_ca.cert.pem", e / "governance.p7s", e / "permissions.p7s"};
}

eprosima::fastrtps::rtps::PropertyPolicy security_properties(const SecuritySettings& s) {
  if (s.identity.empty())
    throw std::runtime_error("DDS security: no identity given for keystore " + s.keystore.string());
  const EnclaveFiles f = enclave_files(s);
  for (const fs::path* p :
       {&f.identity_ca, &f.certificate, &f.private_key, &f.permissions_ca, &f.governance, &f.permissions})
    if (!fs::exists(*p))
      throw std::runtime_error(
          "DDS security: " + p->string() + " does not exist. Fix: create the identity with `confgate security init " +
          s.keystore.string() + " --participant " + s.identity + ":ROLE` (ROLE: camera, gate, consumer, monitor)");
  const auto uri = [](const fs::path& p) { return "file://" + p.string(); };
  eprosima::fastrtps::rtps::PropertyPolicy policy;
  auto& props = policy.properties();
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key));
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions));
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  return policy;
}

}  // namespace confgate::dds
