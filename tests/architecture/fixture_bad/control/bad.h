// A fixture for include_rules_catches_a_bad_include: control/ must not reach up into training/
// or into DDS. Never compiled.
// clang-format off
#include "physics/airframe.h"
#include "training/landing_task.h"
#include <fastdds/dds/domain/DomainParticipant.hpp>
// clang-format on
