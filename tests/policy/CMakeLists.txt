# tests for policy (gradient checks in double precision, optimizers, weight files, inference)
foreach(t adam architectures concat dense layer_norm lstm network param_noise polyak
          policy_inference relu tanh weight_file)
  perch_add_test(${t}_test SOURCES ${t}_test.cpp LIBS perch_policy TIMEOUT 120 LABELS policy)
  # GCC 12 warns inside its own AVX-512 intrinsics under Eigen (GCC bug 105593, a false positive).
  target_compile_options(${t}_test PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endforeach()
