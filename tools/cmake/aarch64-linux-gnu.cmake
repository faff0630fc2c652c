# Cross toolchain for the determinism matrix's aarch64 leg (Debian g++-aarch64-linux-gnu + qemu-user):
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=tools/cmake/aarch64-linux-gnu.cmake
# Tests then run through qemu-aarch64 (CTest uses CMAKE_CROSSCOMPILING_EMULATOR).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu)
set(FACETEX_CROSS_TRIPLE aarch64-linux-gnu)
set(FACETEX_CROSS_DEFLATE arm64)
include(${CMAKE_CURRENT_LIST_DIR}/cross-linux-common.cmake)
