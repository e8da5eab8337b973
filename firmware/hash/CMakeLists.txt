# latctl_hash: FNV-1a 64, the one hash of the project (the gain table's input hash, the DBC bytes a generated
# header came from). Header-only, constexpr, no dependencies: latctl_config and the `dbc codegen` command both
# use it without either linking the other's layer.
add_library(latctl_hash INTERFACE)
add_library(latctl::hash ALIAS latctl_hash)
target_include_directories(latctl_hash INTERFACE include)
