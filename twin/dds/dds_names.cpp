#include "twin/dds/dds_names.h"

#include <stdexcept>

namespace perch::twin {

void validate_namespace(std::string_view ns) {
  const auto bad = [&](const char* why) { throw std::invalid_argument("namespace '" + std::string(ns) + "': " + why); };
  if (ns.empty() || ns.size() > 63) bad("must have 1 to 63 characters");
  if (ns.front() < 'a' || ns.front() > 'z') bad("must start with a lowercase letter");
  for (const char c : ns) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) bad("may contain only a-z, 0-9 and _");
  }
}

std::string set_topic(std::string_view ns, std::string_view name) {
  validate_namespace(ns);
  return "rt/" + std::string(ns) + "/perch/" + std::string(name);
}

std::string shared_topic(std::string_view name) { return "rt/perch/" + std::string(name); }

void validate_domain_id(int domain_id) {
  if (domain_id < 0 || domain_id > 232) {
    throw std::invalid_argument("DDS domain id must be in 0..232, got " + std::to_string(domain_id));
  }
}

}  // namespace perch::twin
