// confgate security init DIR: a DDS Security keystore for confgate's participants.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "confgate/dds/keystore.hpp"
#include "module_commands.hpp"

namespace confgate::cli {
namespace {

struct SecurityOptions {
  std::string dir;
  std::vector<std::string> participants{"uav1-camera:camera", "gate:gate", "ugv1:consumer"};
  int days = 365;
  std::string domains = "0-232";
};

void init(const SecurityOptions& o) {
  dds::KeystoreOptions options;
  options.validity_days = o.days;
  const auto dash = o.domains.find('-');
  try {
    options.domain_min = std::stoi(o.domains.substr(0, dash));
    options.domain_max = dash == std::string::npos ? options.domain_min : std::stoi(o.domains.substr(dash + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("--domains must be ID or MIN-MAX, got '" + o.domains + "'");
  }
  std::vector<dds::KeystoreIdentity> ids;
  for (const auto& p : o.participants) ids.push_back(dds::parse_identity(p));
  dds::create_keystore(o.dir, ids, options);
  std::printf("confgate security: keystore %s (CA public/ca.cert.pem, governance.p7s)\n", o.dir.c_str());
  for (const auto& id : ids)
    std::printf("  enclaves/%-20s role %-8s  node YAML: security: {keystore: %s, identity: %s}\n", id.name.c_str(),
                dds::roles_name(id.roles).c_str(), o.dir.c_str(), id.name.c_str());
  std::printf(
      "  confgate_secure_profiles.xml: Fast DDS profiles confgate_secure_<name> for other programs\n"
      "Keep private/ca.key.pem off the vehicles: it signs new identities.\n");
}

}  // namespace

void add_security_command(CLI::App& app) {
  auto o = std::make_shared<SecurityOptions>();
  CLI::App* cmd = app.add_subcommand("security", module_command_description("security"));
  cmd->require_subcommand(1);
  CLI::App* in =
      cmd->add_subcommand("init",
                          "Create a CA, identities, governance and per-participant permissions (signed) with openssl; "
                          "re-running on an existing DIR keeps its CA and adds or replaces the named identities");
  in->add_option("DIR", o->dir, "keystore directory")->required();
  in->add_option(
        "--participant", o->participants,
        "NAME:ROLE[+ROLE], repeatable; roles: camera (publishes detections), gate (reads detections, publishes "
        "heading_command and gate_status), consumer (reads heading_command and gate_status), monitor (reads all)")
      ->capture_default_str();
  in->add_option("--days", o->days, "validity of certificates and permissions")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  in->add_option("--domains", o->domains, "DDS domain ids the permissions allow: ID or MIN-MAX")->capture_default_str();
  in->callback([o] { init(*o); });
}

}  // namespace confgate::cli
