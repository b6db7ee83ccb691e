// Secure participants over loopback DDS (issue 17): who matches whom, who may write the command
// topics, and what crosses the wire. Every participant here is on this test run's random domain
// with perch's loopback profiles; the security directory is made fresh by `init_store`.
#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>

#include "perch_msgs/PositionSetpointPubSubTypes.h"
#include "px4_msgs/TrajectorySetpointPubSubTypes.h"
#include "tests/temp_path.h"
#include "tests/twin/dds/dds_test_support.h"
#include "twin/app/child_process.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_participant.h"
#include "twin/security/security_store.h"

namespace perch::twin {
namespace {

namespace fs = std::filesystem;
namespace dds = eprosima::fastdds::dds;
namespace msg = perch_msgs::msg::dds_;
using namespace std::chrono_literals;
using SetpointWriter = DdsWriter<msg::PositionSetpoint_PubSubType>;
using SetpointReader = DdsReader<msg::PositionSetpoint_PubSubType>;

// A participant of `role` on this run's domain with the security directory `d` ("" = no
// security, whatever the environment).
DdsParticipantOptions options(const std::string& name, const std::string& role, const fs::path& d,
                              const std::string& profile = "") {
  DdsParticipantOptions o;
  o.domain_id = test::test_domain_id();
  o.name = name;
  o.role = role;
  o.profile = profile;
  o.security_dir = d;
  return o;
}

const std::string kAccess = "dds.sec.access.builtin.Access-Permissions.";

// The Fast DDS QoS an attacker's own code would build, perch's checks bypassed: perch's default
// profile and the security properties of `dir`'s viewer role (its real identity), with
// `overrides` (property name → file) in place of some.
dds::DomainParticipantQos raw_viewer_qos(const fs::path& dir, const std::map<std::string, fs::path>& overrides) {
  (void)DdsParticipant(options("test_profiles", "", ""));  // loads perch's XML profiles
  dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
  EXPECT_EQ(dds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile("perch_participant", qos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  for (const auto& [k, v] : security::participant_properties(dir, "viewer")) {
    const auto o = overrides.find(k);
    qos.properties().properties().emplace_back(k,
                                               o == overrides.end() ? v : "file://" + fs::absolute(o->second).string());
  }
  return qos;
}

class DdsSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ::unsetenv(security::kSecurityEnv);
    fs::remove_all(dir());
    security::init_store(dir());
  }
  static void TearDownTestSuite() { fs::remove_all(dir()); }
  static fs::path dir() { return perch::test::temp_path("dds_security"); }

  static std::string topic() { return set_topic("sec0", kPositionSetpointTopic); }
};

msg::PositionSetpoint_ setpoint(double marker) {
  msg::PositionSetpoint_ s;
  s.episode_id(1);
  s.step(0);
  s.p_des_W({0.0, marker, 2.0});
  s.v_des_W({0.0, 0.0, 0.0});
  s.yaw_des_rad(0.0);
  s.action({0.0, 0.0});
  s.weights_version(1);
  return s;
}

// Every marker (p_des_W[1]) `reader` takes until `timeout`.
std::vector<double> markers(SetpointReader& reader, std::chrono::milliseconds timeout) {
  std::vector<double> out;
  const auto end = std::chrono::steady_clock::now() + timeout;
  msg::PositionSetpoint_ s;
  while (std::chrono::steady_clock::now() < end) {
    while (reader.take(s) == TakeResult::kSample) out.push_back(s.p_des_W()[1]);
    std::this_thread::sleep_for(5ms);
  }
  return out;
}

bool contains(const std::vector<double>& v, double x) { return std::find(v.begin(), v.end(), x) != v.end(); }

TEST_F(DdsSecurity, ThePolicyRoleCommandsAndTheControlRoleReceives) {
  DdsParticipant policy(options("test_policy", "policy", dir()));
  DdsParticipant control(options("test_control", "control", dir()));
  EXPECT_TRUE(policy.secure());
  SetpointWriter writer(policy, topic(), "flight_writer");
  SetpointReader reader(control, topic(), "flight_reader");
  ASSERT_TRUE(test::eventually([&] { return writer.matched_readers() == 1 && reader.matched_writers() == 1; }, 10s))
      << "the authenticated participants never matched";
  ASSERT_TRUE(writer.write(setpoint(1.25)));
  EXPECT_TRUE(contains(markers(reader, 2s), 1.25));
}

// Given a secure writer and reader of the setpoints, when participants without security join
// the domain with a reader and a writer of the same topic, then they match neither secure
// endpoint, read nothing the policy writes, and nothing they write reaches the secure reader.
TEST_F(DdsSecurity, AParticipantWithoutSecurityMatchesNothing) {
  DdsParticipant policy(options("test_policy", "policy", dir()));
  DdsParticipant control(options("test_control", "control", dir()));
  DdsParticipant eavesdropper(options("test_eavesdropper", "", ""));
  DdsParticipant intruder(options("test_intruder", "", ""));
  EXPECT_FALSE(intruder.secure());
  SetpointWriter writer(policy, topic(), "flight_writer");
  SetpointReader reader(control, topic(), "flight_reader");
  SetpointReader sniffer(eavesdropper, topic(), "flight_reader");
  SetpointWriter injector(intruder, topic(), "flight_writer");
  ASSERT_TRUE(test::eventually([&] { return reader.matched_writers() >= 1 && sniffer.matched_writers() >= 1; }, 10s));
  std::this_thread::sleep_for(1s);  // discovery has had its time
  ASSERT_TRUE(writer.write(setpoint(2.5)));
  ASSERT_TRUE(injector.write(setpoint(-7.0)));
  const std::vector<double> got = markers(reader, 2s);
  EXPECT_TRUE(contains(got, 2.5));
  EXPECT_FALSE(contains(got, -7.0)) << "an unauthenticated writer reached the secure reader";
  const std::vector<double> sniffed = markers(sniffer, 200ms);
  EXPECT_TRUE(contains(sniffed, -7.0)) << "the two plain participants match each other (the test's control)";
  EXPECT_FALSE(contains(sniffed, 2.5)) << "an unauthenticated reader got the policy's setpoint";
  // The secure endpoints matched each other only; the plain ones each other only.
  EXPECT_EQ(reader.matched_writers(), 1);
  EXPECT_EQ(writer.matched_readers(), 1);
  EXPECT_EQ(sniffer.matched_writers(), 1);
  EXPECT_EQ(injector.matched_readers(), 1);
}

TEST_F(DdsSecurity, OnlyPermittedRolesMayWriteTheCommandTopics) {
  DdsParticipant viewer(options("test_viewer", "viewer", dir()));
  EXPECT_THROW(SetpointWriter(viewer, topic(), "flight_writer"), std::runtime_error);
  EXPECT_NO_THROW(SetpointReader(viewer, topic(), "flight_reader"));
  DdsParticipant control(options("test_control", "control", dir()));
  EXPECT_THROW(SetpointWriter(control, topic(), "flight_writer"), std::runtime_error)
      << "the controller may not command itself";
  // Only the bridge may command PX4: the policy's certificate cannot write its trajectory setpoint.
  DdsParticipant policy(options("test_policy", "policy", dir()));
  using Px4Setpoint = DdsWriter<px4_msgs::msg::dds_::TrajectorySetpoint_PubSubType>;
  EXPECT_THROW(Px4Setpoint(policy, "rt/fmu/in/trajectory_setpoint", "telemetry_writer"), std::runtime_error);
  DdsParticipant bridge(options("test_bridge", "bridge", dir()));
  EXPECT_NO_THROW(Px4Setpoint(bridge, "rt/fmu/in/trajectory_setpoint", "telemetry_writer"));
}

// Given a valid identity (the viewer's certificate, e.g. taken from a ground station) with
// permissions its holder wrote and signed with a CA of his own (so his own Fast DDS accepts
// them and creates the writer), when it publishes setpoints, then the vehicle's secure control
// reader refuses the writer: remote participants check permissions against perch's CA. Built
// with Fast DDS directly, because perch's participant would refuse those files up front.
TEST_F(DdsSecurity, PermissionsSignedByAnotherCaCannotMoveTheVehicle) {
  const fs::path rogue = perch::test::temp_path("dds_security_rogue");
  fs::remove_all(rogue);
  security::init_store(rogue);
  const dds::DomainParticipantQos qos =
      raw_viewer_qos(dir(), {{kAccess + "permissions_ca", security::ca_certificate_file(rogue)},
                             {kAccess + "governance", security::governance_file(rogue)},
                             {kAccess + "permissions", security::role_files(rogue, "policy").permissions}});
  // The rogue's policy grant names "CN=perch policy": rewrite it for the viewer's subject and
  // sign it with the rogue CA, as an attacker holding that CA would.
  {
    const auto rf = security::role_files(rogue, "policy");
    std::string xml = security::pki::smime_verify(
        rf.permissions, security::pki::read_certificate(security::ca_certificate_file(rogue)));
    const std::string from = "CN=perch policy", to = "CN=perch viewer";
    xml.replace(xml.find(from), from.size(), to);
    const std::string signed_doc =
        security::pki::smime_sign(xml, security::pki::read_certificate(security::ca_certificate_file(rogue)),
                                  security::pki::read_key(security::ca_key_file(rogue)));
    std::ofstream(rf.permissions, std::ios::trunc) << signed_doc;
  }
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipant* intruder = factory->create_participant(test::test_domain_id(), qos);
  ASSERT_NE(intruder, nullptr) << "the rogue's own Fast DDS should accept its self-signed permissions";
  dds::TypeSupport type(new msg::PositionSetpoint_PubSubType());
  ASSERT_EQ(type.register_type(intruder), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  dds::Topic* t = intruder->create_topic(topic(), type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  dds::Publisher* pub = intruder->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  dds::DataWriter* w = pub == nullptr ? nullptr : pub->create_datawriter_with_profile(t, "flight_writer");
  ASSERT_NE(w, nullptr) << "locally its writer is allowed";

  DdsParticipant control(options("test_control", "control", dir()));
  SetpointReader reader(control, topic(), "flight_reader");
  DdsParticipant policy(options("test_policy", "policy", dir()));
  SetpointWriter legit(policy, topic(), "flight_writer");
  ASSERT_TRUE(test::eventually([&] { return reader.matched_writers() >= 1; }, 10s));
  std::this_thread::sleep_for(1s);
  msg::PositionSetpoint_ forged = setpoint(-9.0);
  for (int i = 0; i < 20; ++i) (void)w->write(&forged);
  ASSERT_TRUE(legit.write(setpoint(3.75)));
  const std::vector<double> got = markers(reader, 2s);
  EXPECT_TRUE(contains(got, 3.75));
  EXPECT_FALSE(contains(got, -9.0)) << "a writer with permissions of another CA moved the vehicle";
  EXPECT_EQ(reader.matched_writers(), 1);
  intruder->delete_contained_entities();
  factory->delete_participant(intruder);
  fs::remove_all(rogue);
}

// Given the viewer's certificate and key (taken from a ground station), when its holder signs a
// grant of the setpoints for it with that key (it chains to perch's CA, which is the permissions
// CA too), then Fast DDS itself — perch's own checks bypassed — refuses those permissions: a role
// certificate is no S/MIME signer (extendedKeyUsage clientAuth, twin/security/pki.cpp). Without it
// any role's key could have granted itself every topic (found by a review, 2026-12-20).
TEST_F(DdsSecurity, PermissionsSignedWithARoleKeyAreRefusedByFastDdsItself) {
  const fs::path copy = perch::test::temp_path("dds_security_self_signed");
  fs::remove_all(copy);
  fs::copy(dir(), copy, fs::copy_options::recursive);
  const auto viewer = security::role_files(copy, "viewer");
  {
    std::string xml = security::pki::smime_verify(viewer.permissions,
                                                  security::pki::read_certificate(security::ca_certificate_file(copy)));
    xml.insert(xml.find("<subscribe>"), "<publish><topics><topic>*</topic></topics></publish>\n");
    std::ofstream(viewer.permissions, std::ios::trunc) << security::pki::smime_sign(
        xml, security::pki::read_certificate(viewer.certificate), security::pki::read_key(viewer.key));
  }
  EXPECT_THROW(DdsParticipant(options("test_viewer", "viewer", copy)), std::runtime_error) << "perch's own check";
  // The real files, but the permissions the viewer signed itself.
  const dds::DomainParticipantQos qos = raw_viewer_qos(dir(), {{kAccess + "permissions", viewer.permissions}});
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipant* forged = factory->create_participant(test::test_domain_id(), qos);
  EXPECT_EQ(forged, nullptr) << "Fast DDS accepted permissions signed by a role's key";
  if (forged != nullptr) factory->delete_participant(forged);
  fs::remove_all(copy);
}

TEST_F(DdsSecurity, ATamperedOrExpiredFileIsRefusedWithAMessageNamingIt) {
  const fs::path copy = perch::test::temp_path("dds_security_bad");
  fs::remove_all(copy);
  fs::copy(dir(), copy, fs::copy_options::recursive);
  const std::time_t now = std::time(nullptr);
  security::issue_role(copy, "policy", {now - 10 * 86400, now - 86400});
  try {
    DdsParticipant p(options("test_policy", "policy", copy));
    FAIL() << "an expired certificate was accepted";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("certificate has expired"), std::string::npos) << m;
    EXPECT_NE(m.find(security::role_files(copy, "policy").certificate.string()), std::string::npos) << m;
    EXPECT_NE(m.find("participant 'test_policy' (role policy)"), std::string::npos) << m;
  }
  // The twin's permissions with one topic changed (it grants itself the setpoints).
  const fs::path twin_permissions = security::role_files(copy, "twin").permissions;
  std::string doc;
  {
    std::ifstream in(twin_permissions);
    doc.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto at = doc.find("rt/*/perch/drone_state");
  ASSERT_NE(at, std::string::npos);
  doc.replace(at, 22, "rt/*/perch/position_setpoint");
  std::ofstream(twin_permissions, std::ios::trunc) << doc;
  try {
    DdsParticipant p(options("test_twin", "twin", copy));
    FAIL() << "a tampered permissions file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(twin_permissions.string() + "' does not verify"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(DdsParticipant(options("test_norole", "", copy)), std::runtime_error) << "security on, no role";
  fs::remove_all(copy);
}

// A raw AF_PACKET capture of the loopback interface while a setpoint with a random 8-byte marker
// is written: without security the marker's bytes are on the wire; with security they never are
// (the payload is AES-GCM encrypted). UDP only, so nothing goes through shared memory. Needs
// CAP_NET_RAW (CI runs as root); skipped, saying so, without it.
class LoopbackCapture {
 public:
  LoopbackCapture() {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    sockaddr_ll addr{};
    addr.sll_family = AF_PACKET;
    addr.sll_protocol = htons(ETH_P_ALL);
    addr.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    timeval tv{0, 20000};
    if (addr.sll_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~LoopbackCapture() {
    stop();
    if (fd_ >= 0) ::close(fd_);
  }
  [[nodiscard]] bool ok() const { return fd_ >= 0; }
  void start(double marker) {
    std::memcpy(marker_, &marker, sizeof marker);
    thread_ = std::thread([this] {
      unsigned char buf[65536];
      while (!stop_) {
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n <= 0) continue;
        packets_++;
        if (memmem(buf, static_cast<std::size_t>(n), marker_, sizeof marker_) != nullptr) seen_ = true;
      }
    });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  [[nodiscard]] bool seen() const { return seen_; }
  [[nodiscard]] long packets() const { return packets_; }

 private:
  int fd_ = -1;
  unsigned char marker_[8] = {};
  std::thread thread_;
  std::atomic<bool> stop_{false}, seen_{false};
  std::atomic<long> packets_{0};
};

// The writer side of the capture test, run in a child process (this test binary again, with
// PERCH_TEST_MARKER set) so the sample really crosses the loopback interface: Fast DDS delivers
// between participants of one process without any transport. Skipped unless so started.
TEST(DdsSecurityChild, WritesTheMarkerSetpoint) {
  const char* marker = std::getenv("PERCH_TEST_MARKER");
  if (marker == nullptr) GTEST_SKIP() << "the capture test's child (PERCH_TEST_MARKER unset)";
  const char* dir = std::getenv("PERCH_TEST_MARKER_SECURITY");
  DdsParticipantOptions o = options("test_policy", "policy", dir == nullptr ? "" : dir, kUdpOnlyProfile);
  o.domain_id = std::stoi(std::getenv("PERCH_TEST_MARKER_DOMAIN"));  // the parent's
  DdsParticipant policy(o);
  SetpointWriter writer(policy, set_topic("sec1", kPositionSetpointTopic), "flight_writer");
  ASSERT_TRUE(test::eventually([&] { return writer.matched_readers() == 1; }, 10s));
  ASSERT_TRUE(writer.write(setpoint(std::stod(marker))));
  std::this_thread::sleep_for(1s);  // reliable: repaired if lost, then gone
}

// A setpoint carrying `marker` from a policy (child process) to a control participant (here),
// over UDP loopback, under a capture; returns whether the marker's bytes were on the wire.
bool marker_on_the_wire(const fs::path& security_dir, double marker, bool& delivered) {
  LoopbackCapture capture;
  capture.start(marker);
  DdsParticipant control(options("test_control", "control", security_dir, kUdpOnlyProfile));
  SetpointReader reader(control, set_topic("sec1", kPositionSetpointTopic), "flight_reader");
  char text[64];
  std::snprintf(text, sizeof text, "%.17g", marker);
  ::setenv("PERCH_TEST_MARKER", text, 1);
  ::setenv("PERCH_TEST_MARKER_DOMAIN", std::to_string(test::test_domain_id()).c_str(), 1);
  if (security_dir.empty()) {
    ::unsetenv("PERCH_TEST_MARKER_SECURITY");
  } else {
    ::setenv("PERCH_TEST_MARKER_SECURITY", security_dir.c_str(), 1);
  }
  ChildProcess child({"/proc/self/exe", "--gtest_filter=DdsSecurityChild.WritesTheMarkerSetpoint"});
  ::unsetenv("PERCH_TEST_MARKER");
  delivered = contains(markers(reader, 4s), marker);
  const std::optional<int> code = child.wait_for(15s);
  std::string out;
  (void)child.read_output(out);
  EXPECT_EQ(code, std::optional<int>(0)) << out;
  capture.stop();
  EXPECT_GT(capture.packets(), 0);
  return capture.seen();
}

TEST_F(DdsSecurity, ACommandsPayloadNeverCrossesTheWireInClear) {
  if (!LoopbackCapture().ok()) GTEST_SKIP() << "no raw socket on lo (needs CAP_NET_RAW): capture not run";
  std::mt19937_64 rng(std::random_device{}());
  const double plain_marker = 1000.0 + std::uniform_real_distribution<double>(0, 1)(rng);
  const double secure_marker = 2000.0 + std::uniform_real_distribution<double>(0, 1)(rng);
  bool delivered = false;
  EXPECT_TRUE(marker_on_the_wire("", plain_marker, delivered)) << "the capture does not see a plain payload";
  EXPECT_TRUE(delivered);
  EXPECT_FALSE(marker_on_the_wire(dir(), secure_marker, delivered)) << "the secure payload crossed in clear";
  EXPECT_TRUE(delivered) << "and the permitted reader decrypted it";
}

}  // namespace
}  // namespace perch::twin
