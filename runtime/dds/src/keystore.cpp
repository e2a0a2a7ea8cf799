#include "confgate/dds/keystore.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace confgate::dds {
namespace fs = std::filesystem;

namespace {

struct RoleTopics {
  std::vector<const char*> publish, subscribe;
};

RoleTopics topics_of(Role r) {
  switch (r) {
    case Role::kCamera:
      return {{"detections"}, {}};
    case Role::kGate:
      return {{"heading_command", "gate_status"}, {"detections"}};
    case Role::kConsumer:
      return {{}, {"heading_command", "gate_status"}};
    case Role::kMonitor:
      return {{}, {"detections", "heading_command", "gate_status"}};
  }
  return {};
}

std::string iso_utc(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string domains_xml(const KeystoreOptions& o, const std::string& indent) {
  return indent + "<domains><id_range><min>" + std::to_string(o.domain_min) + "</min><max>" +
         std::to_string(o.domain_max) + "</max></id_range></domains>\n";
}

void write_file(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

// Runs openssl with these arguments (no shell); throws with its output on failure.
void openssl(const std::vector<std::string>& args) {
  char log_name[] = "/tmp/confgate-openssl-XXXXXX";
  const int log = mkstemp(log_name);
  if (log < 0) throw std::runtime_error("cannot create a temporary file for openssl's output");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, log, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log, STDERR_FILENO);
  std::vector<std::string> all{"openssl"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "openssl", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (rc == 0) waitpid(pid, &status, 0);
  close(log);
  std::ifstream in(log_name);
  std::stringstream output;
  output << in.rdbuf();
  unlink(log_name);
  std::string command;
  for (const auto& a : all) command += (command.empty() ? "" : " ") + a;
  if (rc != 0)
    throw std::runtime_error("cannot run openssl (" + std::string(std::strerror(rc)) +
                             "). Fix: install it (sudo apt-get install openssl)");
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0))
    throw std::runtime_error("openssl failed: " + command + "\n" + output.str());
}

void new_key(const fs::path& key) {
  openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", key.string()});
  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
}

void sign(const fs::path& ca_cert, const fs::path& ca_key, const fs::path& document, const fs::path& signed_out) {
  openssl({"smime", "-sign", "-text", "-in", document.string(), "-out", signed_out.string(), "-signer",
           ca_cert.string(), "-inkey", ca_key.string()});
}

std::string profiles_xml(const fs::path& dir) {
  std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- Made by `confgate security init`: one secure participant profile per enclave. -->\n"
      "<profiles xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n";
  std::vector<fs::path> enclaves;
  if (fs::is_directory(dir / "enclaves"))
    for (const auto& e : fs::directory_iterator(dir / "enclaves"))
      if (e.is_directory()) enclaves.push_back(e.path());
  std::sort(enclaves.begin(), enclaves.end());
  for (const auto& e : enclaves) {
    const std::string f = "file://" + e.string() + "/";
    const auto prop = [](const std::string& name, const std::string& value) {
      return "          <property><name>" + name + "</name><value>" + value + "</value></property>\n";
    };
    xml += "  <participant profile_name=\"confgate_secure_" + e.filename().string() +
           "\">\n    <rtps>\n"
           "      <propertiesPolicy>\n        <properties>\n" +
           prop("dds.sec.auth.plugin", "builtin.PKI-DH") +
           prop("dds.sec.auth.builtin.PKI-DH.identity_ca", f + "identity_ca.cert.pem") +
           prop("dds.sec.auth.builtin.PKI-DH.identity_certificate", f + "cert.pem") +
           prop("dds.sec.auth.builtin.PKI-DH.private_key", f + "key.pem") +
           prop("dds.sec.access.plugin", "builtin.Access-Permissions") +
           prop("dds.sec.access.builtin.Access-Permissions.permissions_ca", f + "permissions_ca.cert.pem") +
           prop("dds.sec.access.builtin.Access-Permissions.governance", f + "governance.p7s") +
           prop("dds.sec.access.builtin.Access-Permissions.permissions", f + "permissions.p7s") +
           prop("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC") +
           "        </properties>\n      </propertiesPolicy>\n    </rtps>\n  </participant>\n";
  }
  return xml + "</profiles>\n";
}

bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > 64) return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) return false;
  return n != "." && n != "..";
}

}  // namespace

Role parse_role(const std::string& t) {
  if (t == "camera") return Role::kCamera;
  if (t == "gate") return Role::kGate;
  if (t == "consumer") return Role::kConsumer;
  if (t == "monitor") return Role::kMonitor;
  throw std::invalid_argument("unknown role '" + t + "'; expected camera, gate, consumer or monitor");
}

const char* role_name(Role r) {
  switch (r) {
    case Role::kCamera:
      return "camera";
    case Role::kGate:
      return "gate";
    case Role::kConsumer:
      return "consumer";
    case Role::kMonitor:
      return "monitor";
  }
  return "?";
}

std::string roles_name(const std::vector<Role>& roles) {
  std::string out;
  for (Role r : roles) out += (out.empty() ? "" : "+") + std::string(role_name(r));
  return out;
}

KeystoreIdentity parse_identity(const std::string& t) {
  const auto colon = t.find(':');
  if (colon == std::string::npos)
    throw std::invalid_argument("participant '" + t + "' must be NAME:ROLE, e.g. gate:gate or ugv1:consumer");
  KeystoreIdentity id{t.substr(0, colon), {}};
  std::string rest = t.substr(colon + 1);
  for (std::size_t at = 0;;) {
    const auto plus = rest.find('+', at);
    id.roles.push_back(parse_role(rest.substr(at, plus == std::string::npos ? std::string::npos : plus - at)));
    if (plus == std::string::npos) break;
    at = plus + 1;
  }
  if (!valid_name(id.name))
    throw std::invalid_argument("participant name '" + id.name + "' must be 1-64 characters of letters, digits, - _ .");
  return id;
}

std::string governance_xml(const KeystoreOptions& o) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n    <domain_rule>\n" +
         domains_xml(o, "      ") +
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n"
         "      <topic_access_rules>\n        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n      </topic_access_rules>\n"
         "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
}

std::string permissions_xml(const KeystoreIdentity& id, const KeystoreOptions& o, std::time_t now) {
  RoleTopics t;
  const auto add = [](std::vector<const char*>& to, const std::vector<const char*>& from) {
    for (const char* n : from)
      if (std::find_if(to.begin(), to.end(), [&](const char* x) { return std::strcmp(x, n) == 0; }) == to.end())
        to.push_back(n);
  };
  for (Role r : id.roles) {
    const RoleTopics rt = topics_of(r);
    add(t.publish, rt.publish);
    add(t.subscribe, rt.subscribe);
  }
  const auto block = [](const char* kind, const std::vector<const char*>& names) {
    if (names.empty()) return std::string();
    std::string b = std::string("        <") + kind + ">\n          <topics>\n";
    for (const char* n : names) b += std::string("            <topic>rt/*/") + n + "</topic>\n";
    // The ROS 2 graph topic (ros_graph.hpp), as SROS2 grants it to every node.
    b += "            <topic>ros_discovery_info</topic>\n";
    return b + "          </topics>\n        </" + kind + ">\n";
  };
  std::string rules = block("publish", t.publish) + block("subscribe", t.subscribe);
  std::string grant =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n    <grant name=\"" +
      id.name +
      "\">\n"
      "      <subject_name>CN=" +
      id.name +
      "</subject_name>\n"
      "      <validity>\n        <not_before>" +
      iso_utc(now - 86400) +
      "</not_before>\n"
      "        <not_after>" +
      iso_utc(now + static_cast<std::time_t>(o.validity_days) * 86400) +
      "</not_after>\n"
      "      </validity>\n";
  // A role with nothing to allow still needs a rule for the schema; DENY does the rest.
  if (!rules.empty()) grant += "      <allow_rule>\n" + domains_xml(o, "        ") + rules + "      </allow_rule>\n";
  return grant + "      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
}

void create_keystore(const fs::path& dir_in, const std::vector<KeystoreIdentity>& identities,
                     const KeystoreOptions& o) {
  if (o.validity_days < 1) throw std::invalid_argument("validity must be at least 1 day");
  if (!(0 <= o.domain_min && o.domain_min <= o.domain_max && o.domain_max <= 232))
    throw std::invalid_argument("domains must satisfy 0 <= min <= max <= 232");
  const fs::path dir = fs::absolute(dir_in);
  fs::create_directories(dir / "public");
  fs::create_directories(dir / "private");
  fs::create_directories(dir / "enclaves");
  const fs::path ca_cert = dir / "public" / "ca.cert.pem", ca_key = dir / "private" / "ca.key.pem";
  const std::string days = std::to_string(o.validity_days);
  if (!fs::exists(ca_cert) || !fs::exists(ca_key)) {
    new_key(ca_key);
    openssl({"req", "-x509", "-new", "-key", ca_key.string(), "-out", ca_cert.string(), "-days", days, "-sha256",
             "-subj", "/CN=confgate CA", "-addext", "basicConstraints=critical,CA:TRUE", "-addext",
             "keyUsage=critical,digitalSignature,keyCertSign,cRLSign"});
  }
  write_file(dir / "governance.xml", governance_xml(o));
  sign(ca_cert, ca_key, dir / "governance.xml", dir / "governance.p7s");
  const std::time_t now = std::time(nullptr);
  for (const auto& id : identities) {
    if (!valid_name(id.name))
      throw std::invalid_argument("participant name '" + id.name + "' is not a valid enclave name");
    if (id.roles.empty()) throw std::invalid_argument("participant '" + id.name + "' has no role");
    const fs::path e = dir / "enclaves" / id.name;
    fs::remove_all(e);
    fs::create_directories(e);
    new_key(e / "key.pem");
    openssl({"req", "-new", "-key", (e / "key.pem").string(), "-subj", "/CN=" + id.name, "-out",
             (e / "cert.csr").string()});
    openssl({"x509", "-req", "-in", (e / "cert.csr").string(), "-CA", ca_cert.string(), "-CAkey", ca_key.string(),
             "-set_serial", std::to_string(now) + std::to_string(&id - identities.data()), "-days", days, "-sha256",
             "-out", (e / "cert.pem").string()});
    fs::remove(e / "cert.csr");
    fs::copy_file(ca_cert, e / "identity_ca.cert.pem");
    fs::copy_file(ca_cert, e / "permissions_ca.cert.pem");
    fs::copy_file(dir / "governance.p7s", e / "governance.p7s");
    write_file(e / "permissions.xml", permissions_xml(id, o, now));
    sign(ca_cert, ca_key, e / "permissions.xml", e / "permissions.p7s");
    write_file(e / "role", roles_name(id.roles) + "\n");
  }
  write_file(dir / "confgate_secure_profiles.xml", profiles_xml(dir));
}

}  // namespace confgate::dds
