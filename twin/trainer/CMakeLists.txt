# The DDS trainer (`perch train --source dds`, dds_train.h): episode stream -> replay rows -> TD3
# updates -> weights on rt/perch/policy_weights. DDS glue around perch_training.
add_library(perch_dds_trainer STATIC
  dds_episode_source.cpp
  dds_train.cpp
)
target_link_libraries(perch_dds_trainer PUBLIC perch_dds perch_training)
