add_subdirectory(params)
add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(builtin_gains)
