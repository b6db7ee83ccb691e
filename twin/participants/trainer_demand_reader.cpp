#include "twin/participants/trainer_demand_reader.h"

#include <chrono>

#include <spdlog/spdlog.h>

#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"

namespace perch::twin {

using Clock = std::chrono::steady_clock;

TrainerDemandReader::TrainerDemandReader(DdsParticipant& participant, std::string who)
    : who_(std::move(who)),
      reader_(participant, shared_topic(kTrainerDemandTopic), "latched_reader"),
      reject_log_(who_) {}

const std::optional<TrainerDemandMsg>& TrainerDemandReader::latest() {
  TrainerDemandMsg m;
  while (reader_.take(m) == TakeResult::kSample) {
    if (const std::string why = check(m); !why.empty()) {
      reject_log_.reject("trainer_demand at " + std::to_string(m.updates()) + " updates: " + why);
      continue;
    }
    latest_ = m;
  }
  return latest_;
}

bool TrainerDemandReader::wait_for_data(ShutdownSignal& shutdown, std::uint64_t next_episode) {
  const auto wants = [&] { return latest() && latest_->more_data(); };
  if (wants()) return true;
  const auto t0 = Clock::now();
  if (latest_) {
    spdlog::debug("{}: episode {} waits for the trainer (at {} updates, {} policy steps: no data wanted)", who_,
                  next_episode, latest_->updates(), latest_->policy_steps());
  } else {
    spdlog::info("{}: episode {} waits for a trainer's demand (rt/perch/{})", who_, next_episode, kTrainerDemandTopic);
  }
  DdsWaiter w;
  w.attach(reader_.data_condition());
  w.attach(shutdown.condition());
  while (!wants()) {
    if (shutdown.requested()) return false;
    (void)w.wait(std::chrono::seconds(1));
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  waited_s_ += s;
  spdlog::debug("{}: episode {} waited {:.3f} s for the trainer", who_, next_episode, s);
  return true;
}

}  // namespace perch::twin
