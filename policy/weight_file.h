#pragma once
// Weight files: a versioned little-endian binary with the architecture (NetworkSpec) in the
// header, the flat float32 parameter vector, and a CRC-32 over everything before it.
// The byte layout is specified in docs/networks.md.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "policy/network.h"

namespace perch::policy {

inline constexpr char kWeightFileMagic[8] = {'P', 'E', 'R', 'C', 'H', 'N', 'N', '\0'};
/// The newest format version this build reads and writes. Each file is written in the oldest
/// version that holds its network (docs/networks.md): 1, 2 for late_at_input, 3 for layers or
/// last_hidden, so the files of older networks are what they always were.
inline constexpr std::uint32_t kWeightFileVersion = 3;

/// Raised by every load failure; what() names the file and what was wrong.
class WeightFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, as zlib's crc32).
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

/// Serializes spec + params into the byte layout of docs/networks.md.
std::vector<std::uint8_t> encode_weights(const NetworkSpec& spec, const Vec<float>& params);
/// Parses bytes; throws WeightFileError (prefixed with `source`) for a bad magic, an unsupported
/// version, an invalid architecture, a truncated or oversized file, a checksum mismatch, or
/// non-finite parameters. If `expected` is given, a different architecture is also rejected.
Vec<float> decode_weights(const std::vector<std::uint8_t>& bytes, const std::string& source, NetworkSpec& spec_out,
                          const NetworkSpec* expected = nullptr);

/// Writes a network's weights (float32) to path.
void save_weights(const Network<float>& net, const std::filesystem::path& path);
/// Loads into net; the file's architecture must equal net.spec().
void load_weights(const std::filesystem::path& path, Network<float>& net);
/// Reads the architecture and parameters of a file without a network.
Vec<float> read_weights(const std::filesystem::path& path, NetworkSpec& spec_out);

}  // namespace perch::policy
