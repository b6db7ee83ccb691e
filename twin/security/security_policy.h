#pragma once
// Who may do what on a perch DDS domain (issue 17, docs/security.md): the participant roles, the
// topics each may publish and subscribe, and how each topic is protected on the wire. From these
// tables come the two DDS Security documents (OMG DDS Security 1.1, §9.4): the governance document
// (one per domain: discovery, liveliness and payload protection per topic) and one permissions
// document per role (an allow rule of publish/subscribe topic patterns, everything else denied).
// Pure data and text: no OpenSSL, no Fast DDS (pki.h signs the documents, security_store.h lays
// them out on disk).
//
// Topic patterns are DDS topic names with fnmatch(3) wildcards, as Fast DDS 2.9 matches them
// (StringMatching::matchPattern, no FNM_PATHNAME: '*' also matches '/'): "rt/*/perch/drone_state"
// is that topic of every twin set; "rt/*fmu/in/*" is every PX4 input, with or without a vehicle
// namespace (twin/dds/dds_names.h, twin/px4/px4_bridge.h).

#include <string>
#include <string_view>
#include <vector>

namespace perch::twin::security {

/// How a topic's traffic is protected (DDS Security's ProtectionKind).
enum class Protection { kSign, kEncrypt };

/// One governance rule: the topics matching `pattern` and the protection of their submessages
/// (metadata: DATA, HEARTBEAT, ACKNACK, ...) and of their serialized payload (data). Rules are
/// tried in order; the first match wins.
struct TopicProtection {
  std::string pattern;
  Protection metadata;
  Protection data;
  std::string why;  ///< shown by `perch security check`
};

/// A participant role: the certificate's common name is "perch <name>", and its permissions
/// allow exactly these topic patterns.
struct Role {
  std::string name;  ///< e.g. "policy"
  std::string what;  ///< one line for `perch security check`
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};

/// Every role, in `perch security init`'s order: twin, control, policy, trainer, bridge, viewer,
/// px4-sim.
[[nodiscard]] const std::vector<Role>& roles();
/// The role called `name`; throws std::invalid_argument naming it and listing the roles.
[[nodiscard]] const Role& role(std::string_view name);

/// The governance rules: command topics (setpoints, rotor commands, PX4 inputs, policy weights)
/// encrypted, submessages and payload; everything else (telemetry, goals, episode streams) with
/// signed submessages and an encrypted payload. (A signed-only payload, data_protection_kind
/// SIGN, is what the issue asked for telemetry, but Fast DDS 2.9.1 cannot decode it: every
/// sample is dropped with "Error decoding encoded payload" (observed 2026-12-20, lockstep demo);
/// encryption is a superset of its guarantees, docs/security.md.)
[[nodiscard]] const std::vector<TopicProtection>& topic_protections();

/// The governance document (unsigned XML) for DDS domains 0..232: no unauthenticated
/// participant, join access control, discovery and liveliness encrypted, RTPS messages signed,
/// the topic rules above with read and write access control on every topic.
[[nodiscard]] std::string governance_xml();

/// Validity of a permissions grant, UTC, "YYYY-MM-DDThh:mm:ss" (Fast DDS reads it as local
/// time: perch's participants run with TZ unset or UTC).
struct GrantValidity {
  std::string not_before;
  std::string not_after;
};

/// The permissions document (unsigned XML) of `role` for the certificate subject `subject`
/// (its RFC 2253 form, as pki::subject_rfc2253 gives it).
[[nodiscard]] std::string permissions_xml(const Role& role, const std::string& subject, const GrantValidity& validity);

/// What a permissions document allows, read back from its XML (`perch security check`).
struct Grant {
  std::string subject;
  GrantValidity validity;
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  std::string default_rule;  ///< "DENY" for perch's documents
};
/// Parses a permissions document (the signed file's content). Throws std::runtime_error naming
/// `source` and what is malformed.
[[nodiscard]] std::vector<Grant> parse_permissions(const std::string& xml, const std::string& source);

/// The protection the governance gives `topic` (the first matching rule); throws if none matches.
[[nodiscard]] const TopicProtection& protection_of(const std::string& topic);
/// Whether `pattern` (fnmatch, as Fast DDS) matches `topic`.
[[nodiscard]] bool topic_matches(const std::string& pattern, const std::string& topic);

[[nodiscard]] const char* to_string(Protection p);

}  // namespace perch::twin::security
