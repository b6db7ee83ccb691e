# perch_policy: neural network layers with forward and backward passes, the actor and critic of
# Fig. B.1, Adam, Polyak averaging, parameter noise, weight files and inference. Eigen only.
option(PERCH_POLICY_OPENMP "Let Eigen run matrix products on several threads (OpenMP)" OFF)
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
target_link_libraries(perch_policy PUBLIC Eigen3::Eigen)
# Off by default: at these sizes a second thread gains little, and on a shared 2-core machine an
# oversubscribed OpenMP team is ~20x slower (measured on the regression smoke test).
if(PERCH_POLICY_OPENMP)
  find_package(OpenMP REQUIRED)  # libgomp, part of GCC
  target_link_libraries(perch_policy PUBLIC OpenMP::OpenMP_CXX)
endif()
# Eigen's matrix product takes its packing buffers from the stack up to this size and from the
# heap beyond it (default 128 KiB); the LSTM's products over T·B = 3072 columns need ~1.5 MiB.
# PUBLIC so every translation unit that instantiates these products agrees.
target_compile_definitions(perch_policy PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=4194304)
# GCC 12 warns inside its own AVX-512 intrinsics under Eigen (GCC bug 105593, a false positive).
target_compile_options(perch_policy PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
