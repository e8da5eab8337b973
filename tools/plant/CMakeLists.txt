# latctl_plant: the simulated vehicle world (road geometry, nonlinear single-track vehicle, EPS actuator, camera and
# motion sensors, scenario files). `latctl sim` drives it faster than real time, `latctl plant` in real time (HIL).
add_library(latctl_plant STATIC
  src/road.cpp
  src/road_projection.cpp
  src/iso3888.cpp
  src/tyre.cpp
  src/single_track.cpp
  src/eps.cpp
  src/torque_eps.cpp
  src/noise.cpp
  src/camera.cpp
  src/motion_sensor.cpp
  src/plant_params.cpp
  src/scenario.cpp
  src/scenario_road.cpp
  src/scenario_script.cpp
  src/plant.cpp
)
add_library(latctl::plant ALIAS latctl_plant)
target_include_directories(latctl_plant PUBLIC include)
target_link_libraries(latctl_plant PUBLIC latctl::core latctl::config PRIVATE latctl::warnings)
# Shipped scenarios are found by name in the source tree (override with $LATCTL_SCENARIO_DIR).
target_compile_definitions(latctl_plant PRIVATE LATCTL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/tools/scenarios")
