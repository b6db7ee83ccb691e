#include "physics/data_dir.h"

#include <cstdlib>
#include <system_error>

namespace perch::physics {
namespace {

// PREFIX/share/perch when this process is PREFIX/bin/<exe> and that folder holds perch's airframes.
std::filesystem::path installed_data_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const std::filesystem::path share = exe.parent_path().parent_path() / "share" / "perch";
  return std::filesystem::is_directory(share / "physics" / "airframes", ec) ? share : std::filesystem::path();
}

}  // namespace

std::filesystem::path data_dir() {
  if (const char* dir = std::getenv("PERCH_DATA_DIR"); dir != nullptr && *dir != '\0') return dir;
  static const std::filesystem::path installed = installed_data_dir();
  if (!installed.empty()) return installed;
  return PERCH_SOURCE_DIR;
}

}  // namespace perch::physics
