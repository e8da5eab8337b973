# latctl_hal: the OS boundary. CanBus and its implementations (SocketCAN, candump file, in-memory, null), the
# candump log format, the periodic timer, the RT set-up helpers, a helper thread for blocking work, and the
# service manager's notifications (libsystemd). Depends on nothing of ours.
add_library(latctl_hal STATIC
  src/bus_factory.cpp
  src/can_bus.cpp
  src/candump_bus.cpp
  src/candump_file.cpp
  src/candump_format.cpp
  src/candump_line.cpp
  src/clock.cpp
  src/helper_thread.cpp
  src/memory_bus.cpp
  src/multi_bus.cpp
  src/periodic_timer.cpp
  src/rt_setup.cpp
  src/service_notify.cpp
  src/socketcan_bus.cpp
  src/socketcan_logic.cpp
  src/socketcan_sys.cpp
)
add_library(latctl::hal ALIAS latctl_hal)
target_include_directories(latctl_hal PUBLIC include)
target_link_libraries(latctl_hal PUBLIC Threads::Threads PRIVATE PkgConfig::libsystemd latctl::warnings)
# The candump parser clears and copies small fixed-size structs per line. GCC's generic x86-64 tuning expands those
# as `rep stos` / `rep movs`, whose start-up cost measured as a quarter of the replay's parse time; plain unrolled
# word stores are what the data sizes (<= 128 bytes) want.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(src/candump_line.cpp src/candump_format.cpp src/candump_file.cpp PROPERTIES
    COMPILE_OPTIONS "-mstringop-strategy=unrolled_loop;-mmemset-strategy=unrolled_loop:256:noalign,libcall:-1:noalign")
endif()
