# CMake toolchain for tools/baremetal: Debian's arm-none-eabi-gcc (packages gcc-arm-none-eabi,
# libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib) for the Cortex-M7 of QEMU's mps2-an500 board, with its
# double-precision FPU (FPv5-D16, hard-float ABI: newlib's thumb/v7e-m+dp/hard multilib).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No OS to link a test program against: CMake's compiler checks build a static library instead.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(FACETEX_BAREMETAL_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${FACETEX_BAREMETAL_CPU_FLAGS}")
# -Wno-psabi: GCC notes that a C++17 ABI detail changed in GCC 7.1 (the whole image is built with one compiler).
set(CMAKE_CXX_FLAGS_INIT "${FACETEX_BAREMETAL_CPU_FLAGS} -Wno-psabi")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${FACETEX_BAREMETAL_CPU_FLAGS}")
