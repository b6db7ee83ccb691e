#include "twin/dds/policy_weights_message.h"

#include <fstream>
#include <iterator>

#include "policy/weight_file.h"

namespace perch::twin {

namespace {

// The header's hidden layer sizes, input to output.
std::vector<std::uint32_t> hidden_sizes(const policy::NetworkSpec& spec) {
  std::vector<std::uint32_t> out;
  for (int w : policy::hidden_widths(spec)) out.push_back(static_cast<std::uint32_t>(w));
  return out;
}

// Header of the message for a spec (everything but version and blob).
void fill_header(const policy::NetworkSpec& spec, PolicyWeightsMsg& msg) {
  msg.architecture(architecture_name(spec));
  msg.obs_dim(static_cast<std::uint32_t>(spec.step_input_dim));
  msg.act_dim(static_cast<std::uint32_t>(spec.output_dim));
  msg.hidden(hidden_sizes(spec));
}

std::string list(const std::vector<std::uint32_t>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

}  // namespace

std::string architecture_name(const policy::NetworkSpec& spec) { return spec.recurrent ? "lstm" : "mlp"; }

PolicyWeightsMsg to_message(const std::vector<std::uint8_t>& bytes, std::uint64_t version) {
  policy::NetworkSpec spec;
  (void)policy::decode_weights(bytes, "policy weights", spec, nullptr);
  PolicyWeightsMsg msg;
  msg.version(version);
  fill_header(spec, msg);
  msg.blob(bytes);
  return msg;
}

PolicyWeightsMsg to_message(const policy::NetworkSpec& spec, const policy::Vec<float>& params, std::uint64_t version) {
  PolicyWeightsMsg msg;
  msg.version(version);
  fill_header(spec, msg);
  msg.blob(policy::encode_weights(spec, params));
  return msg;
}

PolicyWeightsMsg weights_file_message(const std::filesystem::path& path, std::uint64_t version) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw policy::WeightFileError(path.string() + ": cannot open for reading");
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  try {
    return to_message(bytes, version);
  } catch (const policy::WeightFileError& e) {
    throw policy::WeightFileError(path.string() + ": " + e.what());
  }
}

std::string check_header(const PolicyWeightsMsg& msg, const policy::NetworkSpec& expected) {
  const std::string arch = architecture_name(expected);
  const std::string got = msg.architecture().to_string();
  if (got != arch) return "architecture \"" + got + "\", expected \"" + arch + "\"";
  if (msg.obs_dim() != static_cast<std::uint32_t>(expected.step_input_dim))
    return "obs_dim " + std::to_string(msg.obs_dim()) + ", expected " + std::to_string(expected.step_input_dim);
  if (msg.act_dim() != static_cast<std::uint32_t>(expected.output_dim))
    return "act_dim " + std::to_string(msg.act_dim()) + ", expected " + std::to_string(expected.output_dim);
  const std::vector<std::uint32_t> hidden = hidden_sizes(expected);
  if (msg.hidden() != hidden) return "hidden " + list(msg.hidden()) + ", expected " + list(hidden);
  return "";
}

DecodedWeights from_message(const PolicyWeightsMsg& msg) {
  DecodedWeights out;
  out.version = msg.version();
  out.params =
      policy::decode_weights(msg.blob(), "policy weights v" + std::to_string(msg.version()), out.spec, nullptr);
  // The header must describe the blob it carries (a receiver trusts the header for its check).
  const std::string mismatch = check_header(msg, out.spec);
  if (!mismatch.empty())
    throw policy::WeightFileError("policy weights v" + std::to_string(msg.version()) +
                                  ": header does not match its blob: " + mismatch);
  return out;
}

std::string accept_weights(const PolicyWeightsMsg& msg, const policy::NetworkSpec& expected,
                           std::uint64_t current_version, DecodedWeights& out) {
  if (msg.version() <= current_version)
    return "version " + std::to_string(msg.version()) + " is not newer than the running version " +
           std::to_string(current_version);
  const std::string mismatch = check_header(msg, expected);
  if (!mismatch.empty()) return "wrong architecture: " + mismatch;
  try {
    DecodedWeights decoded;
    decoded.version = msg.version();
    decoded.params =
        policy::decode_weights(msg.blob(), "blob of version " + std::to_string(msg.version()), decoded.spec, &expected);
    out = std::move(decoded);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace perch::twin
