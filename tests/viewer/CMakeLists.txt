perch_add_test(scene_renderer_test SOURCES scene_renderer_test.cpp LIBS perch_viewer TIMEOUT 60 LABELS viewer)
perch_add_test(episode_file_test SOURCES episode_file_test.cpp LIBS perch_viewer nlohmann_json::nlohmann_json TIMEOUT 30 LABELS viewer)
perch_add_test(training_plot_test SOURCES training_plot_test.cpp LIBS perch_viewer TIMEOUT 30 LABELS viewer)
perch_add_test(animation_test SOURCES animation_test.cpp LIBS perch_viewer TIMEOUT 30 LABELS viewer)
perch_add_test(episode_view_test SOURCES episode_view_test.cpp LIBS perch_viewer TIMEOUT 60 LABELS viewer)
# Smoke tests of the commands: a tiny `perch view --drop`, and a bad output directory's error.
add_test(NAME perch_view_smoke
         COMMAND perch view --drop 0.3927 --out ${CMAKE_CURRENT_BINARY_DIR}/view_smoke --width 160 --height 120
                 --frames 4)
add_test(NAME perch_view_bad_out COMMAND perch view --drop 0.3927 --out /proc/perch_no_such_dir)
set_tests_properties(perch_view_smoke perch_view_bad_out PROPERTIES TIMEOUT 60 LABELS viewer)
set_tests_properties(perch_view_bad_out PROPERTIES PASS_REGULAR_EXPRESSION "cannot create output directory /proc/perch_no_such_dir")
perch_add_test(live_view_test SOURCES live_view_test.cpp LIBS perch_dds perch_viewer TIMEOUT 90 LABELS viewer)
target_compile_definitions(live_view_test PRIVATE PERCH_EXE="$<TARGET_FILE:perch>")
add_dependencies(live_view_test perch)
# `perch plot` on a small run directory written at configure time.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/plot_smoke/metrics.csv
     "q_updates,success_0,success_0.392699\n0,0,0\n25600,0.6,0.2\n51200,0.9,0.4\n")
add_test(NAME perch_plot_smoke COMMAND perch plot ${CMAKE_CURRENT_BINARY_DIR}/plot_smoke)
set_tests_properties(perch_plot_smoke PROPERTIES TIMEOUT 30 LABELS viewer
                     PASS_REGULAR_EXPRESSION "wrote .*training_curves.png \\(2 curves, 3 rows")
