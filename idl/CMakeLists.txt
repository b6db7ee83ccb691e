# DDS data types, compiled by fastddsgen at build time into the perch_idl library, and the QoS
# profiles (XML) the participants load at start.
set(PERCH_IDL_FILES
  DroneState.idl
  RotorCommand.idl
  PositionSetpoint.idl
  LandingGoal.idl
  TwinControl.idl
  EpisodeEvent.idl
  EpisodeStep.idl
  PolicyWeights.idl
)
set(PERCH_QOS_PROFILES ${CMAKE_CURRENT_SOURCE_DIR}/qos_profiles.xml CACHE INTERNAL "")

set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(GEN_SOURCES "")
foreach(idl ${PERCH_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  set(outs ${GEN_DIR}/perch_msgs/${stem}.h ${GEN_DIR}/perch_msgs/${stem}.cxx
           ${GEN_DIR}/perch_msgs/${stem}PubSubTypes.h ${GEN_DIR}/perch_msgs/${stem}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}/perch_msgs
    COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR}/perch_msgs -I ${CMAKE_CURRENT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    COMMENT "fastddsgen ${idl}"
    VERBATIM)
  list(APPEND GEN_SOURCES ${GEN_DIR}/perch_msgs/${stem}.cxx ${GEN_DIR}/perch_msgs/${stem}PubSubTypes.cxx)
endforeach()

add_library(perch_idl STATIC ${GEN_SOURCES})
# Generated code is not ours: keep its warnings out of our build log.
target_compile_options(perch_idl PRIVATE -w)
target_include_directories(perch_idl SYSTEM PUBLIC ${GEN_DIR})
target_link_libraries(perch_idl PUBLIC fastrtps fastcdr)
