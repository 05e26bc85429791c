# Cross toolchain for the Cortex-M7 firmware: Debian's gcc-arm-none-eabi with picolibc
# (package picolibc-arm-none-eabi). picolibc rather than newlib-nano because newlib's
# printf of a double goes through dtoa, which allocates its big integers with malloc; picolibc
# formats with Ryu in fixed buffers, so the firmware needs no heap at all.
# The CPU flags are those of the STM32F746 on the paper's OpenCR board: single precision FPU
# (fpv5-sp-d16), hard float ABI, so float math runs on the FPU and double math in software.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

find_program(IK6R_ARM_GXX arm-none-eabi-g++ REQUIRED)
get_filename_component(_ik6r_arm_bin "${IK6R_ARM_GXX}" DIRECTORY)
set(CMAKE_C_COMPILER "${_ik6r_arm_bin}/arm-none-eabi-gcc")
set(CMAKE_CXX_COMPILER "${IK6R_ARM_GXX}")
set(CMAKE_ASM_COMPILER "${_ik6r_arm_bin}/arm-none-eabi-gcc")
set(CMAKE_OBJCOPY "${_ik6r_arm_bin}/arm-none-eabi-objcopy" CACHE FILEPATH "")
set(CMAKE_SIZE "${_ik6r_arm_bin}/arm-none-eabi-size" CACHE FILEPATH "")

# No OS to run a test executable on while CMake probes the compiler.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(IK6R_M7_ARCH_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-sp-d16 -mfloat-abi=hard -mthumb")
# The release build of picolibc is optimised for speed (the default one for size: its memset
# stores one byte per 3 instructions, a third of an IK call).
set(IK6R_M7_LIBC_FLAGS "--specs=picolibc.specs --picolibc-buildtype=release")
set(CMAKE_C_FLAGS_INIT "${IK6R_M7_ARCH_FLAGS} ${IK6R_M7_LIBC_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${IK6R_M7_ARCH_FLAGS} ${IK6R_M7_LIBC_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics")
set(CMAKE_ASM_FLAGS_INIT "${IK6R_M7_ARCH_FLAGS}")
# -nostartfiles: startup.cpp is the start-up code; the linker script comes from the project.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-nostartfiles -Wl,--gc-sections")  # CMake links with the compile flags too

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
