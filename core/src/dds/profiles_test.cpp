// Fast DDS XML profiles as a DDS engineer gives them: a file that is missing or broken is an
// error (Fast DDS alone logs it and goes on), and a default participant profile's name and lease
// win over the project's defaults. Its own binary: a loaded default profile stays in the process.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "comutar/information_type.hpp"
#include "dataplane/data_plane.hpp"

namespace comutar {
namespace {

namespace fs = std::filesystem;

class Profiles : public ::testing::Test {
 protected:
  void TearDown() override {
    unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    fs::remove_all(dir);
  }
  std::string write(const std::string& name, const std::string& text) {
    fs::create_directories(dir);
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
  DataPlaneOptions options() const {
    DataPlaneOptions o;
    o.domain_id = 170 + static_cast<int>(::getpid() % 40);
    o.participant_name = "r1";
    return o;
  }
  fs::path dir = fs::temp_directory_path() / ("comutar_profiles_" + std::to_string(::getpid()));
  InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
};

TEST_F(Profiles, AMissingFileIsAnError) {
  DataPlaneOptions o = options();
  o.profiles_file = "/nonexistent/fleet.xml";
  auto plane = DataPlane::create(o, types);
  ASSERT_FALSE(plane.ok());
  EXPECT_EQ(plane.error().message(), "/nonexistent/fleet.xml: no such Fast DDS XML profiles file");
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/nonexistent/env.xml", 1);
  auto from_env = DataPlane::create(options(), types);
  ASSERT_FALSE(from_env.ok());
  EXPECT_EQ(from_env.error().message(),
            "FASTRTPS_DEFAULT_PROFILES_FILE=/nonexistent/env.xml: no such Fast DDS XML profiles file");
}

TEST_F(Profiles, ABrokenFileIsAnError) {
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", write("broken.xml", "<profiles><participant").c_str(), 1);
  auto plane = DataPlane::create(options(), types);
  ASSERT_FALSE(plane.ok());
  EXPECT_NE(plane.error().message().find("broken.xml: not a valid Fast DDS XML profiles file"), std::string::npos)
      << plane.error().message();
}

TEST_F(Profiles, WithoutAProfileTheProjectsDefaultsApply) {
  auto plane = DataPlane::create(options(), types);
  ASSERT_TRUE(plane.ok()) << plane.error().message();
  const std::string d = (*plane)->describe();
  EXPECT_NE(d.find("participant 'r1'"), std::string::npos) << d;
  EXPECT_NE(d.find("lease 20 s (announced every 2 s)"), std::string::npos) << d;
}

TEST_F(Profiles, ExplicitProfileValuesWinOverTheProjectsDefaults) {
  const std::string file = write("fleet.xml", R"(<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="fleet" is_default_profile="true">
    <rtps>
      <name>yard_r1</name>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>7</sec></leaseDuration>
          <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
)");
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", file.c_str(), 1);
  auto plane = DataPlane::create(options(), types);
  ASSERT_TRUE(plane.ok()) << plane.error().message();
  const std::string d = (*plane)->describe();
  EXPECT_NE(d.find("participant 'yard_r1'"), std::string::npos) << d;
  EXPECT_NE(d.find("lease 7 s (announced every 1 s)"), std::string::npos) << d;
  EXPECT_NE(d.find("profiles from " + file), std::string::npos) << d;
}

}  // namespace
}  // namespace comutar
