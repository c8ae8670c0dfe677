# One static library per module; app/ holds the CLI and links them all.
add_subdirectory(core)
add_subdirectory(vision)
add_subdirectory(ingest)
add_subdirectory(dynamics)
add_subdirectory(control)
add_subdirectory(plan)
add_subdirectory(app)
