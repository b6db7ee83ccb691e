#include "training/replay_buffer.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace perch::training {

ReplayBuffer::ReplayBuffer(std::int64_t capacity_transitions, bool overwrite)
    : capacity_(capacity_transitions), overwrite_(overwrite) {
  if (capacity_ <= 0) {
    throw std::invalid_argument("replay buffer: capacity must be > 0 transitions, got " + std::to_string(capacity_));
  }
}

bool ReplayBuffer::add(Episode episode) {
  const std::int64_t n = episode.length();
  if (n < 1 || n > capacity_) return false;
  if (!overwrite_ && size_ + n > capacity_) return false;
  // Ring semantics over transitions, whole episodes at a time, so HER always sees a full episode.
  while (size_ + n > capacity_) {
    size_ -= episodes_.front().episode.length();
    episodes_.pop_front();
  }
  episodes_.push_back({next_id_, std::move(episode)});
  next_id_ += n;
  size_ += n;
  return true;
}

TransitionRef ReplayBuffer::sample(std::mt19937_64& rng) const {
  // Ids of stored transitions are contiguous: [first id of the oldest episode, next_id_).
  const std::int64_t oldest = episodes_.front().first_id;
  std::uniform_int_distribution<std::int64_t> pick(oldest, next_id_ - 1);
  const std::int64_t id = pick(rng);
  // The episode holding id: the last one whose first id is ≤ id.
  auto it = std::upper_bound(episodes_.begin(), episodes_.end(), id,
                             [](std::int64_t v, const Stored& s) { return v < s.first_id; });
  --it;
  return {&it->episode, static_cast<int>(id - it->first_id)};
}

}  // namespace perch::training
