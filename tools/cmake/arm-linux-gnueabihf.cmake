# Cross toolchain for the determinism matrix's armhf leg (32-bit ARMv7 hard-float: Debian g++-arm-linux-gnueabihf
# + qemu-user):
#   cmake -S . -B build-armhf -DCMAKE_TOOLCHAIN_FILE=tools/cmake/arm-linux-gnueabihf.cmake -DFACETEX_TEST_CLI_IN_PROCESS=ON
# Debian's armhf ABI: ARMv7-A, VFPv3-D16 double-precision hardware floating point (IEEE binary32/64 in registers
# of their own width, FLT_EVAL_METHOD 0), no NEON by default; -ffp-contract=off (facetex_flags) keeps VFMA out.
# Tests run through qemu-arm (CTest uses CMAKE_CROSSCOMPILING_EMULATOR).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
# -Wno-psabi: GCC notes on every std::vector<T>::iterator passed by value that its ARM parameter passing changed in
# GCC 7.1 (an ABI note about old objects, nothing of facetex's).
set(CMAKE_C_FLAGS_INIT "-Wno-psabi")
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -L /usr/arm-linux-gnueabihf)
set(FACETEX_CROSS_TRIPLE arm-linux-gnueabihf)
set(FACETEX_CROSS_DEFLATE armhf)
include(${CMAKE_CURRENT_LIST_DIR}/cross-linux-common.cmake)
