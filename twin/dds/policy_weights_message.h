#pragma once
// PolicyWeights_ (idl/PolicyWeights.idl) ↔ weight-file bytes (docs/networks.md), and the checks a
// policy participant runs before it swaps in weights received over DDS. DDS-free apart from the
// generated message type: a trainer publishes with to_message(), a policy accepts with
// accept_weights().
//
// Header fields (what a receiver compares against the network it runs, before it parses the blob):
//   architecture  "mlp" (NetworkSpec::recurrent false) or "lstm" (true)
//   obs_dim       the actor's per-step input size, NetworkSpec::step_input_dim = goal g + s + a_{t−1}
//                 (the whole "actor input size" of the IDL, goal included)
//   act_dim       NetworkSpec::output_dim
//   hidden        the three hidden layer widths, input to output: {H, H, H} (Fig. B.1: layer 1,
//                 the LSTM or second dense layer, layer 3)
//   blob          the weights file, byte for byte; it carries the full NetworkSpec (goal_dim,
//                 window, layer norm, head) and a CRC-32, and must equal the running spec exactly.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "perch_msgs/PolicyWeights.h"
#include "policy/matrix.h"
#include "policy/network.h"

namespace perch::twin {

using PolicyWeightsMsg = perch_msgs::msg::dds_::PolicyWeights_;

/// "mlp" or "lstm" for a spec.
[[nodiscard]] std::string architecture_name(const policy::NetworkSpec& spec);

/// A message for weights-file bytes (parsed once to fill the header; throws
/// policy::WeightFileError naming what is wrong with the bytes).
[[nodiscard]] PolicyWeightsMsg to_message(const std::vector<std::uint8_t>& weight_file_bytes, std::uint64_t version);
/// A message for a network's spec and parameters (encode_weights), e.g. the trainer's actor.
[[nodiscard]] PolicyWeightsMsg to_message(const policy::NetworkSpec& spec, const policy::Vec<float>& params,
                                          std::uint64_t version);
/// A message for a weights file on disk (throws policy::WeightFileError naming the file).
[[nodiscard]] PolicyWeightsMsg weights_file_message(const std::filesystem::path& path, std::uint64_t version);

/// The weights a message carries, once checked.
struct DecodedWeights {
  std::uint64_t version = 0;
  policy::NetworkSpec spec;
  policy::Vec<float> params;
};

/// Why the message's header does not describe `expected` ("" when it does): names the field, the
/// value received and the value expected.
[[nodiscard]] std::string check_header(const PolicyWeightsMsg& msg, const policy::NetworkSpec& expected);

/// Parses a message without a running network: header consistent with the blob, blob a valid
/// weights file. Throws policy::WeightFileError naming the bad field and value.
[[nodiscard]] DecodedWeights from_message(const PolicyWeightsMsg& msg);

/// The policy participant's acceptance rule: version > current_version, header matches
/// `expected`, and the blob is a valid weights file (magic, checksum, finite values) of exactly
/// `expected`. On success fills `out` and returns ""; otherwise returns the reason (the bad field
/// and value) and leaves `out` alone. Never throws for a bad message.
[[nodiscard]] std::string accept_weights(const PolicyWeightsMsg& msg, const policy::NetworkSpec& expected,
                                         std::uint64_t current_version, DecodedWeights& out);

}  // namespace perch::twin
