# perch_policy: neural network layers with forward and backward passes, the actor and critic of
# Fig. B.1, Adam, Polyak averaging, parameter noise, weight files and inference. Eigen only.
find_package(OpenMP REQUIRED)   # Eigen's multi-threaded matrix products (libgomp, part of GCC)
add_library(perch_policy STATIC
  adam.cpp
  architectures.cpp
  dense.cpp
  layer_norm.cpp
  lstm.cpp
  network.cpp
  param_noise.cpp
  policy_inference.cpp
  threads.cpp
  weight_file.cpp)
target_include_directories(perch_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(perch_policy PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
