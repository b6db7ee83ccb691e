#pragma once
// Where perch's data files live: airframes (physics/airframes/), controller gains
// (control/gains/), training configs (training/configs/), the shipped model (policy/models/) and
// the DDS QoS profiles (idl/qos_profiles.xml), under one root with the source tree's layout.

#include <filesystem>

namespace perch::physics {

/// The data root: $PERCH_DATA_DIR when set; else, for an installed perch (`cmake --install`), the
/// share/perch folder beside the running executable's bin/ (PREFIX/share/perch); else the source
/// tree perch was built from (PERCH_SOURCE_DIR), so a build runs from any directory.
[[nodiscard]] std::filesystem::path data_dir();

}  // namespace perch::physics
