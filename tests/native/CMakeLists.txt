add_subdirectory(lsystem)
