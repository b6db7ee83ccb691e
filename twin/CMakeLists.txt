# twin/: everything that talks DDS, and the `perch` executable. One folder and one target per job
# (docs/architecture.md); the algorithm libraries below (physics, control, policy, training,
# viewer) never include anything from here (tests/architecture/include_rules.cmake checks it).
#
#   security/      perch_security       DDS Security: roles, governance/permissions, PKI (no DDS)
#   dds/           perch_dds            participant, endpoints, waiter, names, message <-> struct
#   participants/  perch_participants   the twin, control and policy participants
#   trainer/       perch_dds_trainer    DDS episode source and the trainer fed by twin sets
#   px4/           perch_px4_frames     NED/FRD <-> ENU/FLU frame math (no DDS)
#                  perch_px4_vehicle    PX4's commander + the twin flown by PX4's cascade (no DDS)
#                  perch_px4_session    the bridge's episodes and heartbeat rules (no DDS)
#                  perch_px4_bridge     PX4 uXRCE-DDS topics <-> perch topics
#                  perch_px4_sim        `perch px4-sim`: the vehicle behind PX4's topics
#   app/           perch (executable)   main, the command table, every subcommand, launch, demo
add_subdirectory(security)
add_subdirectory(dds)
add_subdirectory(participants)
add_subdirectory(trainer)
add_subdirectory(px4)
add_subdirectory(app)
