# Cross toolchain: bare-metal Cortex-M4F (STM32F4-class flight controllers: Crazyflie 2.x,
# Pixhawk 1/4 FMU) with Debian's gcc-arm-none-eabi + newlib-nano. Used by the `cortex-m4`
# preset.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
find_program(CMAKE_OBJCOPY arm-none-eabi-objcopy)
find_program(SWARM_ARM_SIZE arm-none-eabi-size)
# There is no OS to link a test executable against; compiler checks build a library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# fpv4-sp-d16 with the hard-float ABI: the core is float-only (types.hpp), so every float
# op stays on the FPU and arguments travel in s-registers.
set(_swarm_m4 "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
# Sections per function/object so --gc-sections drops what the firmware does not call.
# -fno-threadsafe-statics: one core, no RTOS threads touching function statics, and the
# guard calls would pull libstdc++'s __cxa_guard_* (and its abort path) into flash.
# -fno-use-cxa-atexit: static objects are never destroyed on bare metal.
set(CMAKE_C_FLAGS_INIT "${_swarm_m4} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${_swarm_m4} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_swarm_m4} --specs=nano.specs -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
