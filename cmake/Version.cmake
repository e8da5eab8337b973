# The project's one version and the commit a build came from. project(VERSION) in the top-level CMakeLists.txt is
# the only place the version is written; `latctl --version`, `latctl-fw --version`, the start-up report and the
# Debian packages (scripts/package.sh reads CMAKE_PROJECT_VERSION from the cache) all take it from there.
#
# latctl::version is an interface library with one generated header, build/generated-version/latctl/version.hpp.
# The header is rewritten by cmake/version/stamp.cmake on every build, but only when its text changes (a new commit,
# a tree becoming dirty or clean), so an unchanged tree rebuilds nothing; only the few sources that include it
# recompile after a commit.
set(LATCTL_VERSION_DIR ${CMAKE_BINARY_DIR}/generated-version)
set(LATCTL_VERSION_HEADER ${LATCTL_VERSION_DIR}/latctl/version.hpp)
# A build from a source tarball has no .git: the packager can name the commit here instead.
set(LATCTL_GIT_COMMIT "" CACHE STRING "Commit to report when the source tree is not a git checkout (empty: ask git)")
add_custom_target(latctl_version_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${LATCTL_VERSION_HEADER}
          -DVERSION=${PROJECT_VERSION} -DGIT_COMMIT=${LATCTL_GIT_COMMIT} -P ${CMAKE_CURRENT_LIST_DIR}/version/stamp.cmake
  BYPRODUCTS ${LATCTL_VERSION_HEADER}
  COMMENT "Version stamp (git commit of ${PROJECT_SOURCE_DIR})"
  VERBATIM)
add_library(latctl_version INTERFACE)
add_library(latctl::version ALIAS latctl_version)
target_include_directories(latctl_version INTERFACE ${LATCTL_VERSION_DIR})
add_dependencies(latctl_version latctl_version_stamp)
