# The dependency rule (docs/architecture.md) on the real tree, and on a fixture that breaks it, so
# the check is known to fail when it should.
add_test(NAME include_rules COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P
                                    ${CMAKE_CURRENT_SOURCE_DIR}/include_rules.cmake)
add_test(NAME include_rules_catches_a_bad_include
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/fixture_bad -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/include_rules.cmake)
set_tests_properties(include_rules_catches_a_bad_include PROPERTIES
  PASS_REGULAR_EXPRESSION "control/bad.h: #include training/landing_task.h: control/ may include only physics, control.*control/bad.h: #include fastdds/dds/domain/DomainParticipant.hpp: control/ must not use fastdds")
