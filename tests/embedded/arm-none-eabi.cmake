# CMake toolchain file for the Cortex-M4F cross build of the embedded check (issue 29,
# docs/embedded.md): Debian's gcc-arm-none-eabi with newlib, semihosting through rdimon.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
# the compiler checks link a program: without a linker script and start-up code that fails
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(DOBC_MCU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${DOBC_MCU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${DOBC_MCU_FLAGS} -fno-exceptions -fno-rtti")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${DOBC_MCU_FLAGS}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
