# firmware/: the solver on an emulated Cortex-M7 (QEMU mps2-an500), see firmware/README.md.
# The host build cannot compile for the target, so firmware/target/ is its own CMake project,
# configured with the cross toolchain file and built as an external project of this one.
# ctest then runs the firmware under qemu-system-arm and compares it with a host twin.
find_program(IK6R_ARM_GXX arm-none-eabi-g++)
find_program(IK6R_ARM_SIZE arm-none-eabi-size)
find_program(IK6R_QEMU_ARM qemu-system-arm)
find_package(Python3 COMPONENTS Interpreter)
set(IK6R_FIRMWARE_TEST_SAMPLES 300 CACHE STRING "Samples of the paper protocol the firmware tests run in QEMU")
set(IK6R_FIRMWARE_TEST_SEED 20240613 CACHE STRING "Seed of the firmware tests")

set(ik6r_firmware_missing "")
if(NOT IK6R_ARM_GXX OR NOT IK6R_ARM_SIZE)
  list(APPEND ik6r_firmware_missing "arm-none-eabi-g++ (gcc-arm-none-eabi)")
else()
  # picolibc: a printf for doubles that needs no heap (see cmake/arm-none-eabi.cmake).
  execute_process(COMMAND ${IK6R_ARM_GXX} -print-file-name=picolibc.specs
                  OUTPUT_VARIABLE ik6r_picolibc_specs OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT IS_ABSOLUTE "${ik6r_picolibc_specs}")
    list(APPEND ik6r_firmware_missing "picolibc (picolibc-arm-none-eabi)")
  endif()
endif()
if(NOT IK6R_QEMU_ARM)
  list(APPEND ik6r_firmware_missing "qemu-system-arm")
endif()
if(NOT Python3_Interpreter_FOUND)
  list(APPEND ik6r_firmware_missing "python3")
endif()

if(ik6r_firmware_missing)
  string(REPLACE ";" ", " ik6r_firmware_missing "${ik6r_firmware_missing}")
  message(STATUS "firmware: not built, missing ${ik6r_firmware_missing}")
  if(IK6R_BUILD_TESTS)
    add_test(NAME firmware.toolchain
             COMMAND sh -c "echo 'firmware tests skipped: missing ${ik6r_firmware_missing}'; exit 77")
    set_tests_properties(firmware.toolchain PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 10 LABELS firmware)
  endif()
  return()
endif()

include(ExternalProject)
set(ik6r_firmware_dir ${CMAKE_CURRENT_BINARY_DIR}/target)
ExternalProject_Add(ik6r_firmware
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/target
  BINARY_DIR ${ik6r_firmware_dir}
  CMAKE_ARGS
    -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/cmake/arm-none-eabi.cmake
    -DCMAKE_BUILD_TYPE=Release
    -DIK6R_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DIK6R_WERROR=${IK6R_WERROR}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${ik6r_firmware_dir}/ik6r-firmware.elf ${ik6r_firmware_dir}/ik6r-solver-float.elf
                   ${ik6r_firmware_dir}/ik6r-solver-double.elf ${ik6r_firmware_dir}/ik6r-solver-dblsp.elf)

# The host twin: the firmware's protocol steps on the build machine, for the comparison.
add_executable(ik6r-firmware-host-twin host/paper_table_host.cpp)
target_include_directories(ik6r-firmware-host-twin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/protocol)
target_link_libraries(ik6r-firmware-host-twin PRIVATE ik6r::solver ik6r::paper)
ik6r_strict_warnings(ik6r-firmware-host-twin)

if(IK6R_BUILD_TESTS)
  set(ik6r_firmware_check
    ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/firmware/check_firmware.py
    --qemu ${IK6R_QEMU_ARM} --firmware ${ik6r_firmware_dir}/ik6r-firmware.elf
    --samples ${IK6R_FIRMWARE_TEST_SAMPLES} --seed ${IK6R_FIRMWARE_TEST_SEED} --timeout 240)
  # Accuracy on target and equality with the host for the same seed.
  add_test(NAME firmware.paper_table
           COMMAND ${ik6r_firmware_check} --host-twin $<TARGET_FILE:ik6r-firmware-host-twin> --check accuracy)
  # Deterministic cost (instructions under -icount), stack high-water mark and code size. The
  # ceilings hold what is measured, with about 2% to spare, against regressions (explicit-2,
  # 300 poses: float nearest 1,926 instructions per call, all 8 4,788; dbl-sp, double on the
  # single-precision FPU, 16,628 and 30,916, below the paper's 65,520 cycles; deepest stack
  # 1,880 bytes; float solver text 9,290 bytes). The test output prints MET/MISSED against the
  # targets of firmware/README.md for each.
  add_test(NAME firmware.cost
           COMMAND ${ik6r_firmware_check} --check cost
                   --max-float-nearest 1960 --max-float-inverse 4880 --max-dblsp-nearest 16950
                   --max-dblsp-inverse 31500 --max-stack 1984 --max-solver-text 9316
                   --size-tool ${IK6R_ARM_SIZE} --solver-library ${ik6r_firmware_dir}/libik6r_solver_m7.a
                   --size-map ${ik6r_firmware_dir}/ik6r-solver-float.map
                   --size-map ${ik6r_firmware_dir}/ik6r-solver-double.map
                   --size-map ${ik6r_firmware_dir}/ik6r-solver-dblsp.map)
  # A bad command line is an error status, never a hang.
  add_test(NAME firmware.bad_arguments
           COMMAND ${ik6r_firmware_check} --check bad-arguments)
  set_tests_properties(firmware.paper_table firmware.cost firmware.bad_arguments
                       PROPERTIES TIMEOUT 300 LABELS firmware)
endif()
