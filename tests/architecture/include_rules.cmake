# The dependency rule of docs/architecture.md, checked on the source tree (cmake -P):
#
#   physics   ← control ← training → policy        viewer → physics        twin → everything
#
# physics/ and policy/ include no other perch folder; control/ only physics/; training/ physics/,
# control/ and policy/; viewer/ only physics/. None of the five includes twin/, the generated DDS
# types (perch_msgs/), Fast DDS, Fast CDR, CLI11 or spdlog: algorithm libraries stay DDS-free and
# CLI-free, and only twin/ (participants, trainer, bridge, the `perch` executable) uses them.
# A file over 500 lines outside tests/ fails too (one concept per file).
#
# Usage: cmake -DROOT=<source dir> -P include_rules.cmake   (fails with the offending lines)
cmake_minimum_required(VERSION 3.22)
if(NOT ROOT)
  message(FATAL_ERROR "include_rules: give -DROOT=<source dir>")
endif()

set(allowed_physics physics)
set(allowed_policy policy)
set(allowed_control physics control)
set(allowed_training physics control policy training)
set(allowed_viewer physics viewer)
set(perch_folders physics control policy training viewer twin tests idl)
set(forbidden_external perch_msgs fastdds fastrtps fastcdr CLI spdlog)
set(max_lines 500)

set(problems "")
set(checked 0)
foreach(lib physics policy control training viewer)
  file(GLOB_RECURSE sources ${ROOT}/${lib}/*.h ${ROOT}/${lib}/*.cpp)
  foreach(src ${sources})
    math(EXPR checked "${checked} + 1")
    file(STRINGS ${src} lines REGEX "^[ \t]*#[ \t]*include")
    file(RELATIVE_PATH rel ${ROOT} ${src})
    foreach(line IN LISTS lines)
      if(line MATCHES "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"]")
        set(path ${CMAKE_MATCH_1})
        string(REGEX REPLACE "/.*" "" top "${path}")
        if(NOT path MATCHES "/")
          continue()  # <vector>, <png.h>: a standard or system header
        endif()
        if(top IN_LIST forbidden_external)
          string(APPEND problems "${rel}: #include ${path}: ${lib}/ must not use ${top} (DDS and CLI live in twin/)\n")
        elseif(top IN_LIST perch_folders AND NOT top IN_LIST allowed_${lib})
          string(JOIN ", " may ${allowed_${lib}})
          string(APPEND problems "${rel}: #include ${path}: ${lib}/ may include only ${may}\n")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()

# File length, everywhere but tests/.
set(globs "")
foreach(folder physics control policy training viewer twin)
  list(APPEND globs ${ROOT}/${folder}/*.h ${ROOT}/${folder}/*.cpp)
endforeach()
file(GLOB_RECURSE all_sources ${globs})
foreach(src ${all_sources})
  file(READ ${src} content)
  string(REGEX MATCHALL "\n" newlines "${content}")
  list(LENGTH newlines count)
  if(count GREATER max_lines)
    file(RELATIVE_PATH rel ${ROOT} ${src})
    string(APPEND problems "${rel}: ${count} lines, more than ${max_lines}: split it by concept\n")
  endif()
endforeach()

if(problems)
  message(NOTICE "${problems}")  # unwrapped, one offending line per line
  message(FATAL_ERROR "include_rules: the dependency rule is broken (the lines above)")
endif()
message(STATUS "include_rules: ${checked} library files follow the dependency rule")
