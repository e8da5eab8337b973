# deploy: what the Debian package installs besides the executables (scripts/package.sh assembles the package from
# <build>/bin, this folder and <build>/share). Built here: the gain table of every shipped vehicle file, by
# `latctl gaingen` at build time, into <build>/share/latctl/<vehicle>.gains.bin (installed in /usr/share/latctl/;
# the shipped /etc/latctl/latctl-fw.toml names the one of its vehicle). The generator is the build machine's
# (cmake/HostTools.cmake), in a cross build too: the tables are the same bit for bit on every target.
file(GLOB LATCTL_SHIPPED_VEHICLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/config/vehicles/*.toml)
set(LATCTL_SHARE_DIR ${CMAKE_BINARY_DIR}/share/latctl)
set(tables)
foreach(vehicle IN LISTS LATCTL_SHIPPED_VEHICLES)
  get_filename_component(name ${vehicle} NAME_WE)
  set(table ${LATCTL_SHARE_DIR}/${name}.gains.bin)
  add_custom_command(
    OUTPUT ${table}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${LATCTL_SHARE_DIR}
    COMMAND ${LATCTL_BOOTSTRAP_COMMAND} gaingen --vehicle ${vehicle} --table ${table}
    DEPENDS ${LATCTL_BOOTSTRAP_DEPENDS} ${vehicle}
    COMMENT "Generating the shipped gain table of ${name}"
    VERBATIM)
  list(APPEND tables ${table})
endforeach()
add_custom_target(latctl_shipped_gain_tables ALL DEPENDS ${tables})
