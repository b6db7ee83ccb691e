# The `perch` executable: its main plus every `*_command.cpp` of the source tree (each registers
# itself, see command_registry.h). Participants' DDS glue lives here in twin/ and beside each
# participant's folder; algorithm libraries stay DDS-free.
file(GLOB PERCH_COMMAND_SOURCES CONFIGURE_DEPENDS
     ${PERCH_SOURCE_DIR}/physics/*_command.cpp ${PERCH_SOURCE_DIR}/control/*_command.cpp
     ${PERCH_SOURCE_DIR}/policy/*_command.cpp ${PERCH_SOURCE_DIR}/training/*_command.cpp
     ${PERCH_SOURCE_DIR}/twin/*_command.cpp ${PERCH_SOURCE_DIR}/viewer/*_command.cpp)

add_executable(perch perch_main.cpp ${PERCH_COMMAND_SOURCES})
target_include_directories(perch PRIVATE ${PERCH_SOURCE_DIR})
target_compile_definitions(perch PRIVATE PERCH_SOURCE_DIR="${PERCH_SOURCE_DIR}")
target_link_libraries(perch PRIVATE CLI11::CLI11 perch_physics)
