add_subdirectory(lsystem)
add_subdirectory(turtle)
