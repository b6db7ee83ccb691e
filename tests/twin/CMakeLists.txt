# Tests for twin/, one folder per source folder (budget ≤ 120 s each).
add_subdirectory(dds)
add_subdirectory(participants)
add_subdirectory(trainer)
add_subdirectory(px4)
add_subdirectory(app)
add_subdirectory(security)
