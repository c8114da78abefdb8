add_executable(ramus
  main.cpp
  arguments.cpp
  derive_command.cpp
  mesh_commands.cpp
)
target_link_libraries(ramus PRIVATE ramus_core ramus_warnings)
# The README points here: build/ramus
set_target_properties(ramus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
