# perch_viewer: off-screen rendering (OSMesa), PNG/animation output, filmstrips, training plots and
# the episode file format and its recorder. Depends on perch_physics (scene, airframes, the Twin
# for EpisodeRecorder), never on DDS: the live mode's DDS glue is in twin/app/view_command.cpp.
add_library(perch_viewer STATIC
  animation.cpp
  bench_curves.cpp
  camera.cpp
  canvas.cpp
  episode_file.cpp
  episode_recorder.cpp
  episode_view.cpp
  filmstrip.cpp
  image.cpp
  scene_renderer.cpp
  training_plot.cpp
)
target_include_directories(perch_viewer PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_viewer PUBLIC perch_physics PRIVATE PkgConfig::OSMESA PNG::PNG ZLIB::ZLIB nlohmann_json::nlohmann_json)
# GCC 12 reports false maybe-uninitialized warnings inside Eigen's AVX-512 kernels (-march=native).
target_compile_options(perch_viewer PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
