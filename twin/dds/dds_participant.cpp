#include "twin/dds/dds_participant.h"

#include <cstdlib>
#include <mutex>
#include <set>
#include <stdexcept>
#include <vector>

#include <fastrtps/types/TypesBase.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "physics/data_dir.h"
#include "twin/dds/dds_discovery.h"
#include "twin/dds/dds_names.h"
#include "twin/security/security_store.h"

namespace perch::twin {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::filesystem::path default_qos_file() {
  if (const char* env = std::getenv("PERCH_QOS_FILE"); env != nullptr && *env != '\0') return env;
  return physics::data_dir() / "idl" / "qos_profiles.xml";
}

namespace {

// The factory is a process-wide singleton: load each profile file once, under a lock.
void load_profiles_once(const std::filesystem::path& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  const std::lock_guard<std::mutex> lock(mutex);
  const std::string key = std::filesystem::absolute(file).string();
  if (loaded.count(key) != 0) return;
  if (!std::filesystem::exists(file)) {
    throw std::runtime_error("DDS QoS profiles file '" + file.string() + "' does not exist");
  }
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(key) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS QoS profiles file '" + file.string() + "' could not be parsed");
  }
  loaded.insert(key);
}

// DDS Security's plugins and the role's files (security_store.h checks each one first).
bool add_security(const DdsParticipantOptions& o, dds::DomainParticipantQos& qos) {
  const std::filesystem::path dir = o.security_dir ? *o.security_dir : security::security_dir_from_env();
  if (dir.empty()) return false;
  if (o.role.empty()) {
    throw std::runtime_error("DDS: participant '" + o.name + "' has no security role, but security is on (" +
                             dir.string() + ")");
  }
  try {
    for (auto& [name, value] : security::participant_properties(dir, o.role)) {
      qos.properties().properties().emplace_back(name, value);
    }
  } catch (const std::exception& e) {
    throw std::runtime_error("DDS Security, participant '" + o.name + "' (role " + o.role + "): " + e.what());
  }
  return true;
}

// Whether a participant is created enabled is the factory's QoS (process-wide): every perch
// participant is created under one lock, with the factory's autoenable set for that creation and
// put back after it (code that uses the factory directly, e.g. a test's forged participant, gets
// the factory as it was).
dds::DomainParticipant* create_participant(const DdsParticipantOptions& o, const dds::DomainParticipantQos& qos) {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantFactoryQos factory_qos;
  factory->get_qos(factory_qos);
  const bool before = factory_qos.entity_factory().autoenable_created_entities;
  factory_qos.entity_factory().autoenable_created_entities = o.enabled;
  factory->set_qos(factory_qos);
  dds::DomainParticipant* p = o.listener == nullptr
                                  ? factory->create_participant(o.domain_id, qos)
                                  : factory->create_participant(o.domain_id, qos, o.listener, dds::StatusMask::none());
  factory_qos.entity_factory().autoenable_created_entities = before;
  factory->set_qos(factory_qos);
  return p;
}

}  // namespace

DdsParticipant::DdsParticipant(const DdsParticipantOptions& options)
    : domain_id_(options.domain_id), name_(options.name) {
  validate_domain_id(options.domain_id);
  load_profiles_once(options.qos_file);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  // The participant from the XML default profile (transports, discovery), renamed.
  dds::DomainParticipantQos qos = factory->get_default_participant_qos();
  std::vector<DiscoveryServerAddress> servers;
  try {
    if (options.use_discovery_servers) servers = discovery_servers_from_env();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("DDS: ") + e.what());
  }
  std::string profile = options.profile;
  if (const char* env = std::getenv("PERCH_DDS_PROFILE"); profile.empty() && env != nullptr) profile = env;
  if (profile.empty() && !servers.empty()) profile = kNetworkProfile;  // servers are on other hosts
  if (!profile.empty() &&
      factory->get_participant_qos_from_profile(profile, qos) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS: no participant profile '" + profile + "' in " + options.qos_file.string() +
                             " (PERCH_DDS_PROFILE or the participant's options)");
  }
  qos.name(options.name);
  if (options.discovery_server_id >= 0) {
    if (servers.empty()) {
      throw std::runtime_error("DDS: participant '" + options.name + "' is discovery server " +
                               std::to_string(options.discovery_server_id) + ", but $" + kDiscoveryServersEnv +
                               " lists no servers");
    }
    try {
      make_discovery_server(qos, servers, options.discovery_server_id);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("DDS: ") + e.what());
    }
  } else if (!servers.empty()) {
    make_discovery_client(qos, servers);
  }
  secure_ = add_security(options, qos);
  participant_ = create_participant(options, qos);
  if (participant_ == nullptr) throw std::runtime_error(cannot_create());
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = publisher_ == nullptr ? nullptr : participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    destroy();
    throw std::runtime_error("DDS: cannot create the publisher/subscriber of participant '" + options.name + "'");
  }
}

DdsParticipant::~DdsParticipant() { destroy(); }

std::string DdsParticipant::cannot_create() const {
  return "DDS: cannot create participant '" + name_ + "' in domain " + std::to_string(domain_id_) +
         (secure_ ? " with DDS Security (Fast DDS's log above says why)" : "");
}

void DdsParticipant::enable() {
  if (participant_->is_enabled()) return;
  if (participant_->enable() != ReturnCode_t::RETCODE_OK) throw std::runtime_error(cannot_create());
}

void DdsParticipant::destroy() noexcept {
  if (participant_ == nullptr) return;
  // Readers and writers are owned (and deleted first) by their DdsReader/DdsWriter; what is
  // left here are the publisher, subscriber and topics.
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
  publisher_ = nullptr;
  subscriber_ = nullptr;
  topics_.clear();
}

dds::Topic& DdsParticipant::topic_of_type(const std::string& name, const std::string& type_name,
                                          dds::TypeSupport (*make_type)()) {
  if (auto it = topics_.find(name); it != topics_.end()) {
    if (it->second->get_type_name() != type_name) {
      throw std::runtime_error("DDS topic '" + name + "' already has type " + it->second->get_type_name() + ", not " +
                               type_name);
    }
    return *it->second;
  }
  if (participant_->find_type(type_name).empty()) {
    dds::TypeSupport type = make_type();
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("DDS: cannot register type " + type_name);
    }
  }
  dds::Topic* topic = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("DDS: cannot create topic '" + name + "'");
  topics_.emplace(name, topic);
  return *topic;
}

}  // namespace perch::twin
