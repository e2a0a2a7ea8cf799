#include "confgate/dds/security.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

namespace confgate::dds {
namespace {
namespace fs = std::filesystem;

TEST(Security, PropertiesPointAtTheEnclave) {
  const fs::path ks = fs::temp_directory_path() / "confgate_test_security_ks";
  const fs::path e = ks / "enclaves" / "gate";
  fs::create_directories(e);
  for (const char* f :
       {"identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem", "governance.p7s", "permissions.p7s"})
    std::ofstream(e / f) << "x";
  const auto policy = security_properties({ks, "gate"});
  std::map<std::string, std::string> p;
  for (const auto& prop : policy.properties()) p[prop.name()] = prop.value();
  EXPECT_EQ(p["dds.sec.auth.plugin"], "builtin.PKI-DH");
  EXPECT_EQ(p["dds.sec.access.plugin"], "builtin.Access-Permissions");
  EXPECT_EQ(p["dds.sec.crypto.plugin"], "builtin.AES-GCM-GMAC");
  // Fast DDS wants file:// followed by the path (absolute here: file:///...).
  EXPECT_EQ(p["dds.sec.auth.builtin.PKI-DH.private_key"], "file://" + (e / "key.pem").string());
  EXPECT_EQ(p["dds.sec.access.builtin.Access-Permissions.permissions"], "file://" + (e / "permissions.p7s").string());
  fs::remove(e / "permissions.p7s");
  try {
    security_properties({ks, "gate"});
    FAIL();
  } catch (const std::runtime_error& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("permissions.p7s does not exist"), std::string::npos) << m;
    EXPECT_NE(m.find("confgate security init"), std::string::npos) << m;
  }
  fs::remove_all(ks);
}

}  // namespace
}  // namespace confgate::dds
