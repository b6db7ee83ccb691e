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
  TrainerDemand.idl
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

# PX4's uXRCE-DDS types (px4_msgs::msg::dds_::*_, the subset the real-drone bridge uses; PX4 v1.15
# layouts, see each file), generated into px4_msgs/: #include "px4_msgs/VehicleOdometryPubSubTypes.h".
set(PERCH_PX4_IDL_FILES
  px4/VehicleOdometry.idl
  px4/TrajectorySetpoint.idl
  px4/OffboardControlMode.idl
  px4/VehicleCommand.idl
  px4/VehicleStatus.idl
  px4/VehicleStatusV1.idl
  px4/VehicleLandDetected.idl
)
foreach(idl ${PERCH_PX4_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  set(outs ${GEN_DIR}/px4_msgs/${stem}.h ${GEN_DIR}/px4_msgs/${stem}.cxx
           ${GEN_DIR}/px4_msgs/${stem}PubSubTypes.h ${GEN_DIR}/px4_msgs/${stem}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}/px4_msgs
    COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR}/px4_msgs ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    COMMENT "fastddsgen ${idl}"
    VERBATIM)
  list(APPEND GEN_SOURCES ${GEN_DIR}/px4_msgs/${stem}.cxx ${GEN_DIR}/px4_msgs/${stem}PubSubTypes.cxx)
endforeach()

add_library(perch_idl STATIC ${GEN_SOURCES})
# Generated code is not ours: keep its warnings out of our build log.
target_compile_options(perch_idl PRIVATE -w)
target_include_directories(perch_idl SYSTEM PUBLIC ${GEN_DIR})
target_link_libraries(perch_idl PUBLIC fastrtps fastcdr)
