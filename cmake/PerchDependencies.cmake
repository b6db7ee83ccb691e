# Every third-party dependency perch uses, found in one place. All are Debian packages
# (see README.md "Dependencies" for the reason each one is here).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)          # libeigen3-dev
find_package(PkgConfig REQUIRED)
# Bullet built with double precision (libbullet-dev ships both): the cross-model tests compare
# against a double-precision RK4 integration, and float would swamp the tolerance.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)   # libbullet-dev
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)           # libosmesa6-dev
find_package(fastcdr REQUIRED)                        # libfastcdr-dev
find_package(fastrtps 2.9 REQUIRED)                   # libfastrtps-dev (Fast DDS 2.9)
find_program(FASTDDSGEN fastddsgen REQUIRED)          # fastddsgen 2.3
find_package(CLI11 2.1 REQUIRED)                      # libcli11-dev
find_package(nlohmann_json 3.10 REQUIRED)             # nlohmann-json3-dev
find_package(spdlog REQUIRED)                         # libspdlog-dev
find_package(tomlplusplus 3 REQUIRED)                 # libtomlplusplus-dev
find_package(PNG REQUIRED)                            # libpng-dev
find_package(box2d 2.4 REQUIRED)                      # libbox2d-dev (LunarLander of the RL reference suite)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)   # libssl-dev: DDS Security's keys, certificates, signed documents
find_package(tinyxml2 REQUIRED)                       # libtinyxml2-dev: reading permissions documents back
find_package(Threads REQUIRED)
if(PERCH_BUILD_TESTS)
  find_package(GTest REQUIRED)                        # libgtest-dev
  # cyclonedds-dev + cyclonedds-tools (idlc): the PX4 bridge's interop test talks to a peer on another
  # DDS vendor. .ci/setup installs it; without it that one test is not built (said at configure time).
  find_package(CycloneDDS QUIET)
  if(NOT CycloneDDS_FOUND)
    message(STATUS "perch: Cyclone DDS not found: the bridge's interop test (tests/twin/px4/interop) is left out")
  endif()
endif()
if(PERCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)                    # libbenchmark-dev
endif()
