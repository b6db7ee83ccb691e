perch_add_test(scene_renderer_test SOURCES scene_renderer_test.cpp LIBS perch_viewer TIMEOUT 60 LABELS viewer)
perch_add_test(episode_file_test SOURCES episode_file_test.cpp LIBS perch_viewer nlohmann_json::nlohmann_json TIMEOUT 30 LABELS viewer)
perch_add_test(training_plot_test SOURCES training_plot_test.cpp LIBS perch_viewer TIMEOUT 30 LABELS viewer)
