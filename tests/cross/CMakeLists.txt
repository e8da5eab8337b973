# Cross build only: the aarch64 binaries must give the answers the build machine's own (amd64) build gives, byte for
# byte: gain tables of every shipped vehicle, closed-loop SIL runs, and `latctl replay` of candump traces that
# engage the controller (made by the amd64 simulator, through its CAN side) and of the real RAV4 recording.
# same_answers.py runs both builds' `latctl` (the aarch64 one under the emulator) and reports, where they differ, by
# how much. docs/build.md holds the determinism rule this enforces and the evidence behind it.
set(LATCTL_HOST_BIN_DIR "${PROJECT_SOURCE_DIR}/build/bin" CACHE PATH
    "bin/ of a native (amd64) build of this source, e.g. the release preset's build/bin")
string(JOIN " " _latctl_emulator ${CMAKE_CROSSCOMPILING_EMULATOR})
add_test(NAME cross.same_answers_as_host
  COMMAND ${LATCTL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/same_answers.py
          --host-bin ${LATCTL_HOST_BIN_DIR} --target-bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
          --emulator "${_latctl_emulator}" --source ${PROJECT_SOURCE_DIR} --can-data ${LATCTL_CAN_DATA_DIR}
          --objdump ${CMAKE_OBJDUMP}
          --work ${CMAKE_CURRENT_BINARY_DIR}/same_answers)
set_tests_properties(cross.same_answers_as_host PROPERTIES LABELS cross TIMEOUT 900)
