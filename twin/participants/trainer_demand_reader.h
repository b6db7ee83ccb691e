#pragma once
// The twin's and the policy's side of TrainerDemand_ (idl/TrainerDemand.idl, issue 18): a reader
// of rt/perch/trainer_demand that keeps the newest valid demand (bad samples are rejected with a
// logged reason naming the field), and the twin's wait before an episode until the trainer wants
// data (`perch twin --await-demand`). The policy reads the exploration of each new episode from it
// (`perch policy --exploration-from-trainer`, trainer_demand_message.h).

#include <cstdint>
#include <optional>
#include <string>

#include "perch_msgs/TrainerDemandPubSubTypes.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/trainer_demand_message.h"

namespace perch::twin {

class DdsParticipant;
class ShutdownSignal;

class TrainerDemandReader {
 public:
  /// `who` names the participant in the log ("twin twin0", "policy twin0"). Create it before the
  /// participant is enabled.
  TrainerDemandReader(DdsParticipant& participant, std::string who);

  /// Takes what has arrived; the newest valid demand (none before the first).
  const std::optional<TrainerDemandMsg>& latest();
  /// Blocks until the newest demand asks for data (true) or shutdown is requested (false).
  /// Logs once when it has to wait, and how long it waited.
  bool wait_for_data(ShutdownSignal& shutdown, std::uint64_t next_episode);
  /// Seconds spent in wait_for_data in total.
  [[nodiscard]] double waited_s() const { return waited_s_; }

 private:
  std::string who_;
  DdsReader<perch_msgs::msg::dds_::TrainerDemand_PubSubType> reader_;
  RejectLog reject_log_;
  std::optional<TrainerDemandMsg> latest_;
  double waited_s_ = 0.0;
};

}  // namespace perch::twin
