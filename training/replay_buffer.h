#pragma once
// Episode replay buffers (thesis §4.1–4.2.1): the main buffer R is a ring over transitions that
// evicts whole oldest episodes; the demonstration buffer R_D is never overwritten (it refuses
// episodes once full). Sampling is uniform over stored transitions.

#include <cstdint>
#include <deque>
#include <random>

#include "training/episode.h"

namespace perch::training {

/// A stored transition: (episode, step t), with t in [0, length).
struct TransitionRef {
  const Episode* episode = nullptr;
  int t = 0;
};

class ReplayBuffer {
 public:
  /// capacity_transitions > 0; overwrite = false makes a demonstration buffer (R_D).
  ReplayBuffer(std::int64_t capacity_transitions, bool overwrite);

  /// Stores an episode (length ≥ 1). The main buffer evicts its oldest episodes to make room;
  /// the demonstration buffer returns false and stores nothing when the episode would not fit.
  [[nodiscard]] bool add(Episode episode);

  /// A transition drawn uniformly over all stored transitions. Requires size() > 0.
  [[nodiscard]] TransitionRef sample(std::mt19937_64& rng) const;

  [[nodiscard]] std::int64_t size() const { return size_; }  ///< stored transitions
  [[nodiscard]] std::int64_t capacity() const { return capacity_; }
  [[nodiscard]] std::int64_t episodes() const { return static_cast<std::int64_t>(episodes_.size()); }
  [[nodiscard]] std::int64_t total_added() const { return next_id_; }  ///< transitions ever added
  [[nodiscard]] const Episode& episode(std::int64_t i) const { return episodes_[i].episode; }

 private:
  struct Stored {
    std::int64_t first_id;  ///< global id of the episode's first transition
    Episode episode;
  };
  std::int64_t capacity_;
  bool overwrite_;
  std::deque<Stored> episodes_;
  std::int64_t size_ = 0;
  std::int64_t next_id_ = 0;  ///< global id the next added transition gets
};

}  // namespace perch::training
