# twin/app: the `perch` executable's commands end to end.
perch_add_test(launch_spec_test SOURCES launch_spec_test.cpp LIBS perch_app TIMEOUT 30)
perch_add_test(launch_command_test SOURCES launch_command_test.cpp LIBS perch_participants perch_app TIMEOUT 90)
add_dependencies(launch_command_test perch)
perch_add_test(train_eval_cli_test SOURCES train_eval_cli_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 120)
add_dependencies(train_eval_cli_test perch)
perch_add_test(bench_rl_cli_test SOURCES bench_rl_cli_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 120)
add_dependencies(bench_rl_cli_test perch)
target_include_directories(train_eval_cli_test PRIVATE ${PERCH_SOURCE_DIR})  # tests/twin/app/run_command.h
target_include_directories(bench_rl_cli_test PRIVATE ${PERCH_SOURCE_DIR})
perch_add_test(live_view_test SOURCES live_view_test.cpp LIBS perch_dds perch_viewer TIMEOUT 90 LABELS viewer)
target_compile_definitions(live_view_test PRIVATE PERCH_EXE="$<TARGET_FILE:perch>")
add_dependencies(live_view_test perch)

# `perch demo` (the README's main job) end to end: the shipped policy flies its default approach,
# the judge's verdict is printed and the episode file and both pictures are written. The outcome
# itself is the policy's business (docs/results.md); the test checks the wiring.
add_test(NAME perch_demo_smoke
         COMMAND ${CMAKE_COMMAND} -E env
                 sh -c "rm -rf demo_smoke && $<TARGET_FILE:perch> demo --out demo_smoke && test -s demo_smoke/episode.json && test -s demo_smoke/touchdown.png && test -s demo_smoke/filmstrip.png")
set_tests_properties(perch_demo_smoke PROPERTIES TIMEOUT 60)
add_test(NAME perch_demo_bad_angle COMMAND perch demo --angle 2.0 --no-render --out demo_bad)
set_tests_properties(perch_demo_bad_angle PROPERTIES PASS_REGULAR_EXPRESSION "--angle must be in \\[0, pi/2\\) rad, got 2")

# A tiny `perch view --drop`, and a bad output directory's error.
add_test(NAME perch_view_smoke
         COMMAND perch view --drop 0.3927 --out ${CMAKE_CURRENT_BINARY_DIR}/view_smoke --width 160 --height 120
                 --frames 4)
add_test(NAME perch_view_bad_out COMMAND perch view --drop 0.3927 --out /proc/perch_no_such_dir)
set_tests_properties(perch_view_smoke perch_view_bad_out PROPERTIES TIMEOUT 60 LABELS viewer)
set_tests_properties(perch_view_bad_out PROPERTIES PASS_REGULAR_EXPRESSION "cannot create output directory /proc/perch_no_such_dir")
# `perch plot` on a small run directory written at configure time.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/plot_smoke/metrics.csv
     "q_updates,success_0,success_0.392699\n0,0,0\n25600,0.6,0.2\n51200,0.9,0.4\n")
add_test(NAME perch_plot_smoke COMMAND perch plot ${CMAKE_CURRENT_BINARY_DIR}/plot_smoke)
set_tests_properties(perch_plot_smoke PROPERTIES TIMEOUT 30 LABELS viewer
                     PASS_REGULAR_EXPRESSION "wrote .*training_curves.png \\(2 curves, 3 rows")

# `cmake --install` puts perch and its data files on a prefix; the installed perch runs from any
# directory and reads its data from PREFIX/share/perch (physics/data_dir.h), not the source tree.
set(install_prefix ${CMAKE_CURRENT_BINARY_DIR}/install_smoke)
add_test(NAME perch_install_smoke
         COMMAND sh -c "rm -rf '${install_prefix}' && '${CMAKE_COMMAND}' --install '${CMAKE_BINARY_DIR}' --prefix '${install_prefix}' >/dev/null && cd / && '${install_prefix}/bin/perch' demo --in-process --no-render --out '${install_prefix}/demo' && test -s '${install_prefix}/demo/episode.json' && echo install_smoke_ok")
set_tests_properties(perch_install_smoke PROPERTIES TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "install_smoke/share/perch/policy/models/landing_mlp_seed1.pnw.*landing judge: landed.*install_smoke_ok")

# `perch --help` lists every subcommand of the command table, in its order.
add_test(NAME perch_help_lists_every_command COMMAND perch --help)
set_tests_properties(perch_help_lists_every_command PROPERTIES TIMEOUT 10 PASS_REGULAR_EXPRESSION
  "demo.*train.*eval.*plot.*bench-rl.*view.*drop.*step-response.*launch.*twin.*control.*policy.*publish-weights.*px4-bridge.*px4-sim.*security")
# Commands return their exit codes: the demo's failed landing (5π/16, slid off) is 3, not 0 or 1.
add_test(NAME perch_demo_failed_landing_exit_code
         COMMAND sh -c "'$<TARGET_FILE:perch>' demo --in-process --angle 0.9817 --no-render --out demo_fail; test $? -eq 3")
set_tests_properties(perch_demo_failed_landing_exit_code PROPERTIES TIMEOUT 60)
# --rt-priority (SCHED_FIFO for the participants) refuses a priority outside 1..99, naming it.
add_test(NAME perch_twin_bad_rt_priority COMMAND perch twin --rt-priority 200)
set_tests_properties(perch_twin_bad_rt_priority PROPERTIES TIMEOUT 10
                     PASS_REGULAR_EXPRESSION "--rt-priority: Value 200 not in range 1 to 99")
# Training sets' exploration (perch policy) refuses a negative noise, naming it.
add_test(NAME perch_policy_bad_action_noise
         COMMAND perch policy --weights ${PERCH_SOURCE_DIR}/policy/models/landing_mlp_seed1.pnw --action-noise -0.5)
set_tests_properties(perch_policy_bad_action_noise PROPERTIES TIMEOUT 10
                     PASS_REGULAR_EXPRESSION "action noise must be >= 0, got -0.5")
# A bad discovery-server list (flag or environment) is refused naming the entry, before any DDS entity.
add_test(NAME perch_twin_bad_discovery_servers COMMAND env PERCH_DISCOVERY_SERVERS=10.0.0.1,drone.local
                                                      $<TARGET_FILE:perch> twin --episodes 1)
set_tests_properties(perch_twin_bad_discovery_servers PROPERTIES TIMEOUT 10
                     PASS_REGULAR_EXPRESSION "entry 1 'drone.local' is not an IPv4 address")
add_test(NAME perch_control_bad_discovery_server_flag COMMAND perch control --discovery-server 10.0.0.1:99999)
set_tests_properties(perch_control_bad_discovery_server_flag PROPERTIES TIMEOUT 10
                     PASS_REGULAR_EXPRESSION "'10.0.0.1:99999' has a port outside 1..65535")
