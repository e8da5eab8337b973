# Tests of the hal layer; each helper appends its own latctl_add_gtest block.

latctl_add_gtest(hal_candump_test LABEL hal
  SOURCES candump_line_test.cpp candump_file_test.cpp candump_fast_path_test.cpp candump_stream_test.cpp
  LIBS latctl::hal)

latctl_add_gtest(hal_socketcan_test LABEL hal
  SOURCES socketcan_logic_test.cpp socketcan_sys_test.cpp
  LIBS latctl::hal)

latctl_add_gtest(hal_bus_test LABEL hal
  SOURCES buses_test.cpp multi_bus_test.cpp timer_rt_test.cpp
  LIBS latctl::hal)

# Own binary: the allocation counter replaces malloc and operator new.
latctl_add_gtest(hal_no_alloc_test LABEL hal
  SOURCES no_alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS latctl::hal)

# Needs a kernel with vcan (label hil: run inside the VM by scripts/hil-vm.sh, or on any Linux with vcan0, as
# root). Skips without vcan unless LATCTL_REQUIRE_VCAN=1.
latctl_add_gtest(hal_socketcan_kernel_test LABEL hil
  SOURCES socketcan_kernel_test.cpp
  LIBS latctl::hal)

# The service manager's notifications against a real AF_UNIX socket; own binary for the allocation counter.
latctl_add_gtest(hal_service_notify_test LABEL hal
  SOURCES service_notify_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS latctl::hal)
