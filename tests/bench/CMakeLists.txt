# tests for bench
perch_add_benchmark(dds_bench SOURCES dds_bench.cpp LIBS perch_participants perch_app)
if(TARGET dds_bench)
  add_dependencies(dds_bench perch)  # BM_DdsLockstepStep runs <build>/perch
endif()
# TD3 update of perch's networks vs Eigen's GEMM.
perch_add_benchmark(nn_bench SOURCES nn_bench.cpp LIBS perch_training)
if(TARGET nn_bench)
  target_compile_options(nn_bench PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)  # GCC bug 105593
endif()
# Physics twin step vs a bare Bullet step of the same world.
perch_add_benchmark(physics_bench SOURCES physics_bench.cpp LIBS perch_physics)
# Off-screen render of one 640x480 frame, MSAA on and off, vs clear + readback only.
perch_add_benchmark(viewer_bench SOURCES viewer_bench.cpp LIBS perch_viewer)
# Closed-loop step (geometric controller + twin) vs the bare twin step.
perch_add_benchmark(control_bench SOURCES control_bench.cpp LIBS perch_control)
