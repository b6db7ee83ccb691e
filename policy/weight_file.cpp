#include "policy/weight_file.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

namespace perch::policy {

static_assert(std::endian::native == std::endian::little, "weight files are little-endian and written by memcpy");

namespace {

// Version 1: nine 32-bit architecture fields; version 2 adds late_at_input; version 3 adds layers
// and last_hidden. Each file is written in the oldest version that can hold its network, so the
// files of networks without the newer fields stay what they were.
constexpr std::uint32_t kArchBytesV1 = 36;
constexpr std::uint32_t kArchBytesV2 = 40;
constexpr std::uint32_t kArchBytesV3 = 48;
constexpr std::uint32_t arch_bytes_of(std::uint32_t version) {
  return version == 1 ? kArchBytesV1 : version == 2 ? kArchBytesV2 : kArchBytesV3;
}
std::uint32_t version_for(const NetworkSpec& s) {
  if (s.layers != 3 || s.last_hidden != 0) return 3;
  return s.late_at_input ? 2 : 1;
}
// magic 8, version 4, arch size 4, arch, count 8
constexpr std::size_t header_bytes(std::uint32_t arch_bytes) { return 24 + arch_bytes; }

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}

void put_bytes(std::vector<std::uint8_t>& out, const void* data, std::size_t size) {
  const std::size_t at = out.size();
  out.resize(at + size);
  std::memcpy(out.data() + at, data, size);
}

template <class T>
void put(std::vector<std::uint8_t>& out, T value) {
  put_bytes(out, &value, sizeof(T));
}

template <class T>
T get(const std::vector<std::uint8_t>& in, std::size_t offset) {
  T value;
  std::memcpy(&value, in.data() + offset, sizeof(T));
  return value;
}

std::string describe(const NetworkSpec& s) {
  return "step_input_dim " + std::to_string(s.step_input_dim) + ", goal_dim " + std::to_string(s.goal_dim) +
         ", late_input_dim " + std::to_string(s.late_input_dim) + ", hidden " + std::to_string(s.hidden) +
         ", output_dim " + std::to_string(s.output_dim) + ", window " + std::to_string(s.window) + ", recurrent " +
         std::to_string(s.recurrent) + ", layer_norm " + std::to_string(s.layer_norm) + ", head " +
         std::to_string(static_cast<std::uint32_t>(s.head)) + ", late_at_input " + std::to_string(s.late_at_input) +
         ", layers " + std::to_string(s.layers) + ", last_hidden " + std::to_string(s.last_hidden);
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = make_crc_table();
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

std::vector<std::uint8_t> encode_weights(const NetworkSpec& spec, const Vec<float>& params) {
  validate(spec);
  const std::uint32_t version = version_for(spec);
  const std::uint32_t arch_bytes = arch_bytes_of(version);
  std::vector<std::uint8_t> out;
  out.reserve(header_bytes(arch_bytes) + 4 * static_cast<std::size_t>(params.size()) + 4);
  put_bytes(out, kWeightFileMagic, 8);
  put<std::uint32_t>(out, version);
  put<std::uint32_t>(out, arch_bytes);
  put<std::int32_t>(out, spec.step_input_dim);
  put<std::int32_t>(out, spec.goal_dim);
  put<std::int32_t>(out, spec.late_input_dim);
  put<std::int32_t>(out, spec.hidden);
  put<std::int32_t>(out, spec.output_dim);
  put<std::int32_t>(out, spec.window);
  put<std::uint32_t>(out, spec.recurrent ? 1u : 0u);
  put<std::uint32_t>(out, spec.layer_norm ? 1u : 0u);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(spec.head));
  if (version >= 2) put<std::uint32_t>(out, spec.late_at_input ? 1u : 0u);
  if (version >= 3) {
    put<std::int32_t>(out, spec.layers);
    put<std::int32_t>(out, spec.last_hidden);
  }
  put<std::uint64_t>(out, static_cast<std::uint64_t>(params.size()));
  put_bytes(out, params.data(), 4 * static_cast<std::size_t>(params.size()));
  put<std::uint32_t>(out, crc32(out.data(), out.size()));
  return out;
}

Vec<float> decode_weights(const std::vector<std::uint8_t>& in, const std::string& source, NetworkSpec& spec,
                          const NetworkSpec* expected) {
  auto fail = [&](const std::string& what) { throw WeightFileError(source + ": " + what); };
  if (in.size() < 8 || std::memcmp(in.data(), kWeightFileMagic, 8) != 0)
    fail("not a perch weight file (bad magic; expected \"PERCHNN\\0\")");
  if (in.size() < header_bytes(kArchBytesV1) + 4)
    fail("truncated: " + std::to_string(in.size()) + " bytes, shorter than the " +
         std::to_string(header_bytes(kArchBytesV1) + 4) + "-byte header and checksum");
  const auto version = get<std::uint32_t>(in, 8);
  if (version < 1 || version > kWeightFileVersion)
    fail("unsupported format version " + std::to_string(version) + " (this build reads 1 to " +
         std::to_string(kWeightFileVersion) + ")");
  const auto arch_bytes = get<std::uint32_t>(in, 12);
  const std::uint32_t want_arch = arch_bytes_of(version);
  if (arch_bytes != want_arch)
    fail("architecture block of " + std::to_string(arch_bytes) + " bytes, expected " + std::to_string(want_arch) +
         " for version " + std::to_string(version));
  const std::size_t header = header_bytes(arch_bytes);
  if (in.size() < header + 4)
    fail("truncated: " + std::to_string(in.size()) + " bytes, shorter than the " + std::to_string(header + 4) +
         "-byte header and checksum");
  const auto count = get<std::uint64_t>(in, 16 + arch_bytes);
  if (count > (in.size() - header) / 4)
    fail("truncated: header announces " + std::to_string(count) + " parameters (" +
         std::to_string(header + 4 * count + 4) + " bytes) but the file has " + std::to_string(in.size()) + " bytes");
  const std::size_t expected_size = header + 4 * count + 4;
  if (in.size() < expected_size)
    fail("truncated: expected " + std::to_string(expected_size) + " bytes, got " + std::to_string(in.size()));
  if (in.size() > expected_size)
    fail("trailing data: expected " + std::to_string(expected_size) + " bytes, got " + std::to_string(in.size()));
  const auto stored_crc = get<std::uint32_t>(in, expected_size - 4);
  const auto actual_crc = crc32(in.data(), expected_size - 4);
  if (stored_crc != actual_crc)
    fail("checksum mismatch (stored CRC-32 " + std::to_string(stored_crc) + ", computed " + std::to_string(actual_crc) +
         "): the file is corrupted");

  spec.step_input_dim = get<std::int32_t>(in, 16);
  spec.goal_dim = get<std::int32_t>(in, 20);
  spec.late_input_dim = get<std::int32_t>(in, 24);
  spec.hidden = get<std::int32_t>(in, 28);
  spec.output_dim = get<std::int32_t>(in, 32);
  spec.window = get<std::int32_t>(in, 36);
  const auto recurrent = get<std::uint32_t>(in, 40);
  const auto layer_norm = get<std::uint32_t>(in, 44);
  const auto head = get<std::uint32_t>(in, 48);
  const auto late_at_input = version == 1 ? 0u : get<std::uint32_t>(in, 52);
  if (recurrent > 1 || layer_norm > 1 || late_at_input > 1)
    fail("invalid architecture: recurrent, layer_norm and late_at_input must be 0 or 1, got " +
         std::to_string(recurrent) + ", " + std::to_string(layer_norm) + " and " + std::to_string(late_at_input));
  if (version == 2 && late_at_input != 1)
    fail("invalid architecture: version 2 is written only for late_at_input networks, got late_at_input 0");
  spec.late_at_input = late_at_input == 1;
  spec.layers = version >= 3 ? get<std::int32_t>(in, 56) : 3;
  spec.last_hidden = version >= 3 ? get<std::int32_t>(in, 60) : 0;
  if (version == 3 && spec.layers == 3 && spec.last_hidden == 0)
    fail(
        "invalid architecture: version 3 is written only for networks with layers 2 or a last_hidden, got layers 3 "
        "and last_hidden 0");
  spec.recurrent = recurrent == 1;
  spec.layer_norm = layer_norm == 1;
  spec.head = static_cast<Head>(head);
  try {
    validate(spec);
  } catch (const std::invalid_argument& e) {
    fail(std::string("invalid architecture: ") + e.what());
  }
  if (expected && !(spec == *expected))
    fail("wrong architecture: file has {" + describe(spec) + "}, expected {" + describe(*expected) + "}");
  const Network<float> shape(spec, 1);
  if (static_cast<std::uint64_t>(shape.layout().size()) != count)
    fail("parameter count " + std::to_string(count) + " does not match the architecture {" + describe(spec) +
         "}, which has " + std::to_string(shape.layout().size()));

  Vec<float> params(static_cast<Eigen::Index>(count));
  std::memcpy(params.data(), in.data() + header, 4 * count);
  for (Eigen::Index i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i]))
      fail("non-finite parameter at index " + std::to_string(i) + " (value " + std::to_string(params[i]) + ")");
  }
  return params;
}

namespace {

std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw WeightFileError(path.string() + ": cannot open for reading");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

void save_weights(const Network<float>& net, const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = encode_weights(net.spec(), net.params());
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw WeightFileError(path.string() + ": cannot open for writing");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw WeightFileError(path.string() + ": write failed");
}

void load_weights(const std::filesystem::path& path, Network<float>& net) {
  NetworkSpec spec;
  const Vec<float> loaded = decode_weights(read_file(path), path.string(), spec, &net.spec());
  net.set_params(loaded);
}

Vec<float> read_weights(const std::filesystem::path& path, NetworkSpec& spec_out) {
  return decode_weights(read_file(path), path.string(), spec_out, nullptr);
}

}  // namespace perch::policy
