# The bridge against a PX4 stand-in on Eclipse Cyclone DDS (another vendor), in network namespaces
# the test makes itself (interop_test.sh). The peer's types come from perch's own px4 IDL files,
# compiled by Cyclone's idlc: the same layouts PX4's client writes.
idlc_generate(TARGET perch_cyclone_px4_types
              FILES ${PERCH_SOURCE_DIR}/idl/px4/VehicleOdometry.idl ${PERCH_SOURCE_DIR}/idl/px4/VehicleStatus.idl
                    ${PERCH_SOURCE_DIR}/idl/px4/OffboardControlMode.idl ${PERCH_SOURCE_DIR}/idl/px4/TrajectorySetpoint.idl
              DEFAULT_EXTENSIBILITY final)
add_executable(cyclone_px4_vehicle cyclone_px4_vehicle.c)
target_link_libraries(cyclone_px4_vehicle PRIVATE perch_cyclone_px4_types CycloneDDS::ddsc m)
add_test(NAME px4_bridge_cyclone_interop
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.sh $<TARGET_FILE:perch> $<TARGET_FILE:cyclone_px4_vehicle>
                 ${PERCH_SOURCE_DIR}/policy/models/landing_px4_residual_mlp_seed12.pnw)
set_tests_properties(px4_bridge_cyclone_interop PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS dds
                     PASS_REGULAR_EXPRESSION "one host \\(default profile\\) passed, two hosts \\(companion profile\\) passed")
