# Cross toolchain: 64-bit Arm Linux (companion computers, e.g. a Raspberry Pi 4/5 or a
# Jetson on the vehicle) with Debian's g++-aarch64-linux-gnu. Used by the `aarch64` preset.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Debian multiarch: target libraries live in /usr/lib/aarch64-linux-gnu (packages installed
# as foo:arm64), headers in /usr/include. No CMAKE_FIND_ROOT_PATH on purpose: a root path
# would hide that directory, and CMAKE_LIBRARY_ARCHITECTURE already keeps find_library and
# find_package away from the host's /usr/lib/x86_64-linux-gnu.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# binfmt_misc is not mounted in containers/CI, so the emulator is called explicitly;
# -L points the guest's dynamic loader at the cross libc/libstdc++ that
# g++-aarch64-linux-gnu ships. ctest and gtest_discover_tests both honour this.
find_program(SWARM_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(SWARM_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${SWARM_QEMU_AARCH64};-L;/usr/aarch64-linux-gnu")
endif()
