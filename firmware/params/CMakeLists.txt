# latctl_params: the one declaration of every configuration parameter (key, unit, default, range, doc) as X-macro
# .def files, and the header-only vocabulary they are written in. No dependencies, no heap, no I/O: the core
# includes it to define and validate its parameter struct; config, app and the `latctl params` command read it.
add_library(latctl_params INTERFACE)
add_library(latctl::params ALIAS latctl_params)
target_include_directories(latctl_params INTERFACE include)
