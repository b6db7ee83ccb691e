#pragma once
// RAII ownership of the Fast DDS entities of one perch participant (style.md §9): the domain
// participant with its publisher and subscriber, the topics, and typed writers and readers
// (dds_endpoint.h). Entities are created in a fixed order (QoS profiles, participant, publisher,
// subscriber, then types and topics on demand) and every creation is checked; a failed
// constructor throws naming what failed and leaks nothing, and destruction runs in reverse. A
// participant may be created disabled and enabled once its endpoints exist (the options' enabled).

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace perch::twin {

/// The QoS file participants load: $PERCH_QOS_FILE if set, else idl/qos_profiles.xml of the source
/// tree this binary was built from.
[[nodiscard]] std::filesystem::path default_qos_file();

struct DdsParticipantOptions {
  int domain_id = 0;           ///< DDS domain, 0..232 (ROS_DOMAIN_ID's range)
  std::string name = "perch";  ///< participant name, shown by discovery tools
  /// The participant's security role (twin/security/security_policy.h: "twin", "control",
  /// "policy", "trainer", "bridge", "viewer", "px4-sim"): which certificate and permissions it
  /// loads when security is on. Needed only then.
  std::string role = "";
  std::filesystem::path qos_file = default_qos_file();  ///< Fast DDS XML profiles (idl/qos_profiles.xml)
  /// Participant profile of that file: "" means $PERCH_DDS_PROFILE if set, else the default one
  /// (shared memory + UDP loopback), or kNetworkProfile when $PERCH_DISCOVERY_SERVERS is set
  /// (dds_discovery.h). kUdpOnlyProfile: UDP loopback only.
  std::string profile = "";
  /// DDS Security (issue 17, docs/security.md): the security directory (`perch security init`);
  /// unset means $PERCH_SECURITY (unset or empty: no security); "" means no security whatever
  /// the environment (e.g. the bridge's PX4 side, --px4-no-security).
  std::optional<std::filesystem::path> security_dir = std::nullopt;
  /// ≥ 0: this participant is discovery server `id` of $PERCH_DISCOVERY_SERVERS (dds_discovery.h,
  /// `perch discovery-server`); −1: an ordinary participant (a client of those servers, if set).
  int discovery_server_id = -1;
  /// false: ignore $PERCH_DISCOVERY_SERVERS (the PX4 bridge's PX4 side: a uXRCE-DDS agent or
  /// another vendor's peer is found by standard discovery, never through perch's servers).
  bool use_discovery_servers = true;
  /// Told of every remote participant found and lost (non-owning, must outlive the participant;
  /// only participant discovery is unmasked). Null: none.
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
  /// false: the participant and everything created on it stay disabled (no discovery, no traffic)
  /// until DdsParticipant::enable(). A participant with several readers should create them all
  /// first: Fast DDS 2.9's liveliness protocol walks its list of local readers on a receive thread
  /// without the lock that guards adding to it, so a reader created while data already flows to
  /// another one can crash the process (WLP::sub_liveliness_changed; seen under TSan when a
  /// control participant restarted beside a running twin, realtime_watchdog_test).
  bool enabled = true;
};

/// `options` with `enabled = false` (for a participant's member initialiser list).
[[nodiscard]] inline DdsParticipantOptions disabled_until_enable(DdsParticipantOptions options) {
  options.enabled = false;
  return options;
}

/// The QoS file's UDP-loopback-only participant profile (no shared memory), for domains where a
/// participant may be killed (SIGKILL) beside the others, e.g. real-time sets: a killed process
/// can leave a shared-memory port lock taken, which terminates a survivor (idl/qos_profiles.xml).
/// Use it for every participant of the domain (PERCH_DDS_PROFILE=perch_participant_udp): with
/// Fast DDS 2.9 a UDP-only participant and a shared-memory one discover each other but exchange
/// no data on one host (observed).
inline constexpr const char* kUdpOnlyProfile = "perch_participant_udp";

class DdsParticipant {
 public:
  /// Loads the QoS profiles (once per process and file) and creates the participant, one publisher
  /// and one subscriber; with security on, with the role's identity and permissions (each file
  /// checked first). Throws std::runtime_error naming the file, domain or entity that failed.
  explicit DdsParticipant(const DdsParticipantOptions& options);
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;

  /// Enables a participant created with `enabled = false`, with every reader and writer created on
  /// it so far, in one step before any discovery; endpoints created later are enabled at once.
  /// A no-op when already enabled. Throws std::runtime_error when Fast DDS refuses (e.g. DDS
  /// Security rejects the identity).
  void enable();
  [[nodiscard]] bool enabled() const { return participant_->is_enabled(); }

  /// The topic `name` of type `PubSubType` (a fastddsgen *_PubSubType), created on first use and
  /// owned by this participant. Throws when the name is already used with another type.
  template <class PubSubType>
  eprosima::fastdds::dds::Topic& topic(const std::string& name) {
    PubSubType probe;
    return topic_of_type(name, probe.getName(), [] { return eprosima::fastdds::dds::TypeSupport(new PubSubType()); });
  }

  [[nodiscard]] eprosima::fastdds::dds::DomainParticipant& participant() { return *participant_; }
  [[nodiscard]] eprosima::fastdds::dds::Publisher& publisher() { return *publisher_; }
  [[nodiscard]] eprosima::fastdds::dds::Subscriber& subscriber() { return *subscriber_; }
  [[nodiscard]] int domain_id() const { return domain_id_; }
  [[nodiscard]] const std::string& name() const { return name_; }
  /// Whether the participant runs with DDS Security (authenticated, access-controlled, protected).
  [[nodiscard]] bool secure() const { return secure_; }

 private:
  eprosima::fastdds::dds::Topic& topic_of_type(const std::string& name, const std::string& type_name,
                                               eprosima::fastdds::dds::TypeSupport (*make_type)());
  void destroy() noexcept;
  [[nodiscard]] std::string cannot_create() const;

  int domain_id_ = 0;
  std::string name_;
  bool secure_ = false;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace perch::twin
