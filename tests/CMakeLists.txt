# Test suites mirror the source folders; benchmarks (programs, never tests) live in bench/.
add_subdirectory(idl)
add_subdirectory(physics)
add_subdirectory(control)
add_subdirectory(policy)
add_subdirectory(training)
add_subdirectory(twin)
add_subdirectory(viewer)
add_subdirectory(bench)
