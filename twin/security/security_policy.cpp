#include "twin/security/security_policy.h"

#include <fnmatch.h>

#include <sstream>
#include <stdexcept>

#include <tinyxml2.h>

namespace perch::twin::security {

namespace {

// Topic patterns (twin/dds/dds_names.h: rt/<ns>/perch/<name> per set, rt/perch/<name> shared;
// twin/px4/px4_bridge.h: rt/[<ns>/]fmu/<in|out>/<name>).
std::string per_set(const char* name) { return std::string("rt/*/perch/") + name; }
std::string shared(const char* name) { return std::string("rt/perch/") + name; }
const char* kPx4In = "rt/*fmu/in/*";
const char* kPx4Out = "rt/*fmu/out/*";

std::vector<Role> make_roles() {
  return {
      {"twin",
       "the physics twin: publishes the drone's state, what the policy sees, the goal and the episode stream; "
       "reads rotor commands",
       {per_set("drone_state"), per_set("observed_state"), per_set("landing_goal"), shared("episode_step"),
        shared("episode_event")},
       {per_set("rotor_command"), per_set("twin_control"), shared("trainer_demand")}},
      {"control",
       "the flight controller: reads the state, the goal and the policy's setpoints; publishes rotor commands",
       {per_set("rotor_command")},
       {per_set("drone_state"), per_set("landing_goal"), per_set("position_setpoint")}},
      {"policy",
       "the policy: reads what it may see, the goal and new weights; the only role that publishes position "
       "setpoints",
       {per_set("position_setpoint")},
       {per_set("observed_state"), per_set("landing_goal"), shared("policy_weights"), shared("trainer_demand")}},
      {"trainer",
       "the trainer (and `perch publish-weights`): reads episode streams; the only role that publishes policy "
       "weights and what it asks of the sets",
       {shared("policy_weights"), shared("trainer_demand")},
       {shared("episode_step"), shared("episode_event")}},
      {"bridge",
       "the PX4 bridge: reads PX4's outputs and the policy's setpoints; the only perch role that publishes PX4 "
       "inputs (fmu/in/*)",
       {per_set("drone_state"), per_set("observed_state"), per_set("landing_goal"), kPx4In},
       {per_set("position_setpoint"), kPx4Out}},
      {"viewer",
       "viewers, `perch demo`'s episode collector and ground stations: subscribe to everything, publish nothing",
       {},
       {"rt/*perch/*", kPx4Out}},
      {"px4-sim",
       "the PX4-interface vehicle (`perch px4-sim`, standing in for PX4's uXRCE-DDS agent): publishes fmu/out/*, "
       "reads fmu/in/*",
       {kPx4Out},
       {kPx4In}},
  };
}

std::vector<TopicProtection> make_protections() {
  constexpr Protection kE = Protection::kEncrypt;
  return {
      {per_set("position_setpoint"), kE, kE, "commands the vehicle (the policy's output)"},
      {per_set("rotor_command"), kE, kE, "commands the rotors"},
      {per_set("twin_control"), kE, kE, "starts and stops twin episodes"},
      {kPx4In, kE, kE, "commands PX4 (setpoints, offboard heartbeat, arm/disarm)"},
      {shared("policy_weights"), kE, kE, "replaces the policy that flies"},
      {shared("trainer_demand"), kE, kE, "decides when training sets fly and how they explore"},
      // Payload ENCRYPT, not SIGN: Fast DDS 2.9.1 drops every SIGN-only payload (security_policy.h).
      {"*", Protection::kSign, kE,
       "telemetry, goals and episode streams: signed submessages, readable by permitted roles"},
  };
}

const char* xml_bool(bool b) { return b ? "true" : "false"; }

void append_domains(std::ostringstream& x, const char* indent) {
  x << indent << "<domains><id_range><min>0</min><max>232</max></id_range></domains>\n";
}

void append_topics(std::ostringstream& x, const char* tag, const std::vector<std::string>& topics) {
  if (topics.empty()) return;
  x << "        <" << tag << ">\n          <topics>\n";
  for (const std::string& t : topics) x << "            <topic>" << t << "</topic>\n";
  x << "          </topics>\n        </" << tag << ">\n";
}

[[noreturn]] void malformed(const std::string& source, const std::string& what) {
  throw std::runtime_error("permissions document " + source + ": " + what);
}

const tinyxml2::XMLElement& child(const tinyxml2::XMLElement& parent, const char* name, const std::string& source) {
  const tinyxml2::XMLElement* e = parent.FirstChildElement(name);
  if (e == nullptr) malformed(source, std::string("<") + parent.Name() + "> has no <" + name + ">");
  return *e;
}

std::string text_of(const tinyxml2::XMLElement& e) { return e.GetText() == nullptr ? "" : e.GetText(); }

std::vector<std::string> topics_of(const tinyxml2::XMLElement& rule, const char* tag) {
  std::vector<std::string> out;
  for (const auto* block = rule.FirstChildElement(tag); block != nullptr; block = block->NextSiblingElement(tag)) {
    const auto* topics = block->FirstChildElement("topics");
    for (const auto* t = topics == nullptr ? nullptr : topics->FirstChildElement("topic"); t != nullptr;
         t = t->NextSiblingElement("topic")) {
      out.push_back(text_of(*t));
    }
  }
  return out;
}

}  // namespace

const std::vector<Role>& roles() {
  static const std::vector<Role> all = make_roles();
  return all;
}

const Role& role(std::string_view name) {
  std::string names;
  for (const Role& r : roles()) {
    if (r.name == name) return r;
    names += (names.empty() ? "" : ", ") + r.name;
  }
  throw std::invalid_argument("no security role '" + std::string(name) + "' (roles: " + names + ")");
}

const std::vector<TopicProtection>& topic_protections() {
  static const std::vector<TopicProtection> all = make_protections();
  return all;
}

const char* to_string(Protection p) { return p == Protection::kEncrypt ? "ENCRYPT" : "SIGN"; }

bool topic_matches(const std::string& pattern, const std::string& topic) {
  return fnmatch(pattern.c_str(), topic.c_str(), FNM_NOESCAPE) == 0;
}

const TopicProtection& protection_of(const std::string& topic) {
  for (const TopicProtection& p : topic_protections()) {
    if (topic_matches(p.pattern, topic)) return p;
  }
  throw std::logic_error("no governance rule matches topic '" + topic + "'");
}

std::string governance_xml() {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- perch's DDS Security governance (twin/security/security_policy.cpp, docs/security.md) -->\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_governance.xsd\">\n"
       "  <domain_access_rules>\n    <domain_rule>\n";
  append_domains(x, "      ");
  x << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n"
       "      <topic_access_rules>\n";
  for (const TopicProtection& p : topic_protections()) {
    const bool encrypt = p.metadata == Protection::kEncrypt;
    x << "        <!-- " << p.why << " -->\n"
      << "        <topic_rule>\n"
      << "          <topic_expression>" << p.pattern << "</topic_expression>\n"
      << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
      << "          <enable_liveliness_protection>" << xml_bool(encrypt) << "</enable_liveliness_protection>\n"
      << "          <enable_read_access_control>true</enable_read_access_control>\n"
      << "          <enable_write_access_control>true</enable_write_access_control>\n"
      << "          <metadata_protection_kind>" << to_string(p.metadata) << "</metadata_protection_kind>\n"
      << "          <data_protection_kind>" << to_string(p.data) << "</data_protection_kind>\n"
      << "        </topic_rule>\n";
  }
  x << "      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x.str();
}

std::string permissions_xml(const Role& role, const std::string& subject, const GrantValidity& validity) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- perch's DDS Security permissions of role '"
    << role.name
    << "' (twin/security/security_policy.cpp) -->\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
       "  <permissions>\n"
    << "    <grant name=\"perch_" << role.name << "\">\n"
    << "      <subject_name>" << subject << "</subject_name>\n"
    << "      <validity>\n        <not_before>" << validity.not_before << "</not_before>\n        <not_after>"
    << validity.not_after << "</not_after>\n      </validity>\n"
    << "      <allow_rule>\n";
  append_domains(x, "        ");
  append_topics(x, "publish", role.publish);
  append_topics(x, "subscribe", role.subscribe);
  x << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
  return x.str();
}

std::vector<Grant> parse_permissions(const std::string& xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    malformed(source, "not XML: " + std::string(doc.ErrorStr()));
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Name()) != "dds") malformed(source, "the root element is not <dds>");
  const tinyxml2::XMLElement& permissions = child(*root, "permissions", source);
  std::vector<Grant> grants;
  for (const auto* g = permissions.FirstChildElement("grant"); g != nullptr; g = g->NextSiblingElement("grant")) {
    Grant grant;
    grant.subject = text_of(child(*g, "subject_name", source));
    const tinyxml2::XMLElement& validity = child(*g, "validity", source);
    grant.validity = {text_of(child(validity, "not_before", source)), text_of(child(validity, "not_after", source))};
    for (const auto* rule = g->FirstChildElement("allow_rule"); rule != nullptr;
         rule = rule->NextSiblingElement("allow_rule")) {
      for (std::string& t : topics_of(*rule, "publish")) grant.publish.push_back(std::move(t));
      for (std::string& t : topics_of(*rule, "subscribe")) grant.subscribe.push_back(std::move(t));
    }
    grant.default_rule = text_of(child(*g, "default", source));
    grants.push_back(std::move(grant));
  }
  if (grants.empty()) malformed(source, "no <grant>");
  return grants;
}

}  // namespace perch::twin::security
