# Offline tools: the LQR design library, the plant simulator, the HIL plant, corpus replay (fleet), and the `latctl` command-line front end.
foreach(sub lqr plant sim hil fleet faults)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
add_subdirectory(cli)
