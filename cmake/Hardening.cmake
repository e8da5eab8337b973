# What the shipped binaries are built with beyond the compiler's defaults (Debian's GCC already makes PIE and adds
# RELRO):
#   -D_FORTIFY_SOURCE=2     glibc checks buffer sizes it can see at compile time (memcpy, snprintf, read, ...);
#   -Wl,-z,now              every symbol is bound when the program is loaded. Besides making the GOT read-only
#                           (full RELRO), this keeps the dynamic linker's lazy binding - a lookup, and a lock, at
#                           the first call of each library function - out of the first cycles of the 100 Hz loop.
# Not under the sanitizers or the fuzzer (FORTIFY's wrappers hide accesses from them).
if(NOT LATCTL_SANITIZE AND NOT LATCTL_FUZZ)
  add_compile_definitions($<$<NOT:$<CONFIG:Debug>>:_FORTIFY_SOURCE=2>)
  add_link_options(LINKER:-z,relro LINKER:-z,now)
endif()
