add_subdirectory(lsystem)
add_subdirectory(cli)
add_subdirectory(turtle)
add_subdirectory(mesh)
