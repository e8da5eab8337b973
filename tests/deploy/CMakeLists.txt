# Tests of what is shipped and how it is built: the version stamp, the systemd units, the installed configuration.

latctl_add_gtest(deploy_version_test LABEL deploy
  SOURCES version_test.cpp
  LIBS)
target_compile_definitions(deploy_version_test PRIVATE LATCTL_CMAKE_COMMAND="${CMAKE_COMMAND}")
add_dependencies(deploy_version_test latctl latctl-fw)
