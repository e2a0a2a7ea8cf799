// `confgate security init`: a DDS Security keystore in the SROS2 layout.
//
//   DIR/public/ca.cert.pem            identity and permissions CA (self-signed, EC P-256)
//   DIR/private/ca.key.pem            its key (0600): keep it off the vehicles
//   DIR/governance.xml, .p7s          domain rules: no unauthenticated peers, join
//                                     access control, discovery/liveliness/data encrypted
//   DIR/enclaves/NAME/                one per participant: cert.pem, key.pem,
//                                     identity_ca.cert.pem, permissions_ca.cert.pem,
//                                     governance.p7s, permissions.xml, permissions.p7s
//   DIR/confgate_secure_profiles.xml  a Fast DDS participant profile per enclave
//                                     (confgate_secure_NAME), for any Fast DDS program
//
// The documents are signed (S/MIME) with the CA, using the openssl command.
#pragma once

#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

namespace confgate::dds {

/// What a participant may do; each role grants publish/subscribe on
/// rt/*/<topic> for confgate's topics, and nothing else (default DENY).
///   camera:   publish detections
///   gate:     subscribe detections; publish heading_command, gate_status
///   consumer: subscribe heading_command, gate_status
///   monitor:  subscribe detections, heading_command, gate_status
enum class Role { kCamera, kGate, kConsumer, kMonitor };

struct KeystoreIdentity {
  std::string name;         // certificate subject CN=<name>, enclave directory name
  std::vector<Role> roles;  // the union of their permissions (a node may run several stages)
};

struct KeystoreOptions {
  int validity_days = 365;
  int domain_min = 0, domain_max = 232;
};

/// "gate" -> Role::kGate; throws std::invalid_argument listing the roles.
Role parse_role(const std::string& text);
const char* role_name(Role role);
/// "camera+consumer" -> "camera+consumer" (the canonical spelling of a set of roles).
std::string roles_name(const std::vector<Role>& roles);
/// "NAME:ROLE[+ROLE...]"; throws std::invalid_argument.
KeystoreIdentity parse_identity(const std::string& text);

std::string governance_xml(const KeystoreOptions& options);
std::string permissions_xml(const KeystoreIdentity& identity, const KeystoreOptions& options, std::time_t now);

/// Creates DIR (or reuses its CA if present) and one enclave per identity;
/// an existing enclave of the same name is replaced. Throws std::runtime_error
/// with the openssl command and its output if a step fails.
void create_keystore(const std::filesystem::path& dir, const std::vector<KeystoreIdentity>& identities,
                     const KeystoreOptions& options);

}  // namespace confgate::dds
