# Tests of what is shipped and how it is built: the version stamp, the systemd units, the installed configuration.

latctl_add_gtest(deploy_version_test LABEL deploy
  SOURCES version_test.cpp
  LIBS)
target_compile_definitions(deploy_version_test PRIVATE LATCTL_CMAKE_COMMAND="${CMAKE_COMMAND}")
add_dependencies(deploy_version_test latctl latctl-fw)

latctl_add_gtest(deploy_units_test LABEL deploy
  SOURCES units_test.cpp
  LIBS)
add_dependencies(deploy_units_test latctl-fw)

latctl_add_gtest(deploy_shipped_config_test LABEL deploy
  SOURCES shipped_config_test.cpp
  LIBS)
add_dependencies(deploy_shipped_config_test latctl-fw latctl latctl_shipped_gain_tables)
