// Checkpoint selection (training/checkpoint_selection.h): which files of a run are candidates, in
// which order, the tie rule, and the benchmark seeds it will not use.
#include "training/checkpoint_selection.h"

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace perch::training {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

TEST(CheckpointSelectionTest, CandidatesAreEveryCheckpointsActorsInTrainingOrderThenTheFinalOne) {
  const fs::path run = fs::temp_directory_path() / ("perch_select_" + std::to_string(::getpid()));
  fs::remove_all(run);
  write(run / "checkpoints/u10240/actor.pnw", "a10240");
  write(run / "checkpoints/u10240/actor_target.pnw", "t10240");
  write(run / "checkpoints/u10240/actor_average.pnw", "m10240");  // td3.average_actor_last
  write(run / "checkpoints/u5120/actor.pnw", "a5120");            // 5120 < 10240 although "u5" > "u1"
  write(run / "checkpoints/u5120/critic1.pnw", "c");              // not an actor
  write(run / "checkpoints/ubad/actor.pnw", "x");                 // not u<N>
  write(run / "checkpoints/latest", "u10240");
  write(run / "final/actor.pnw", "a10240");  // the last checkpoint's actor: no second candidate
  std::vector<SelectionCandidate> c = selection_candidates(run);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].name, "u5120/actor");
  EXPECT_EQ(c[0].updates, 5120);
  EXPECT_EQ(c[1].name, "u10240/actor");
  EXPECT_EQ(c[2].name, "u10240/actor_target");
  EXPECT_EQ(c[2].path, run / "checkpoints/u10240/actor_target.pnw");
  EXPECT_EQ(c[3].name, "u10240/actor_average");
  EXPECT_EQ(c[3].updates, 10240);
  // A final actor of its own (a run interrupted after its last checkpoint) is the last candidate.
  write(run / "final/actor.pnw", "a10300");
  c = selection_candidates(run);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[4].name, "final/actor");
  fs::remove_all(run);
  fs::create_directories(run);
  try {
    (void)selection_candidates(run);
    ADD_FAILURE() << "an empty folder has no candidates";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(run.string()), std::string::npos) << e.what();
  }
  fs::remove_all(run);
}

TEST(CheckpointSelectionTest, TheBestMeanWinsTheLaterOneOnATie) {
  std::vector<SelectionCandidate> c(4);
  for (std::size_t i = 0; i < c.size(); ++i) c[i].name = "c" + std::to_string(i);
  c[0].mean_success = 0.5;
  c[1].mean_success = 0.8;
  c[2].mean_success = 0.7;
  c[3].mean_success = 0.8;
  EXPECT_EQ(best_candidate(c), 3u);
  c[3].mean_success = 0.79;
  EXPECT_EQ(best_candidate(c), 1u);
  EXPECT_THROW((void)best_candidate({}), std::invalid_argument);
}

// Validation seeds seed + 1000 j + i must miss the contract's 20260101 + 1000 k + i (k < 7, i < 100).
TEST(CheckpointSelectionTest, ValidationSeedsThatMeetTheBenchmarksAreRefused) {
  BenchmarkOptions o;
  o.angles_rad = {0.0, 0.3927};
  o.episodes = 100;
  o.seed = 90000000;
  EXPECT_FALSE(overlaps_benchmark_seeds(o));
  o.seed = 20260101;
  EXPECT_TRUE(overlaps_benchmark_seeds(o));
  o.seed = 20260050;  // [20260050, 20260150) meets [20260101, 20260201)
  EXPECT_TRUE(overlaps_benchmark_seeds(o));
  o.seed = 20259950;  // [20259950, 20260050): just below
  EXPECT_FALSE(overlaps_benchmark_seeds(o));
  o.seed = 20259101;  // angle 1's seeds [20260101, 20260201) are the benchmark's angle 0
  EXPECT_TRUE(overlaps_benchmark_seeds(o));
  o.angles_rad = {0.0};  // one angle: [20259101, 20259201) only
  EXPECT_FALSE(overlaps_benchmark_seeds(o));
  o.seed = 20261201;  // between the benchmark's angles 1 and 2
  EXPECT_FALSE(overlaps_benchmark_seeds(o));
  o.seed = 20260101;
  std::vector<SelectionCandidate> none;
  EXPECT_THROW(evaluate_candidates({TaskConfig{}}, o, none), std::invalid_argument);
}

}  // namespace
}  // namespace perch::training
