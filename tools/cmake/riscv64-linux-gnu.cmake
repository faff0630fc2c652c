# Cross toolchain for the determinism matrix's riscv64 leg (Debian g++-riscv64-linux-gnu + qemu-user):
#   cmake -S . -B build-riscv64 -DCMAKE_TOOLCHAIN_FILE=tools/cmake/riscv64-linux-gnu.cmake -DFACETEX_PNG_ZLIB=stb \
#         -DFACETEX_TEST_CLI_IN_PROCESS=ON
# RV64GC, lp64d: IEEE binary32/64 in the F/D registers (FLT_EVAL_METHOD 0); -ffp-contract=off (facetex_flags) keeps
# fmadd out. Debian 12 has no riscv64 archive (the port lives outside it), so there is no libdeflate:riscv64 to
# extract: configure with -DFACETEX_PNG_ZLIB=stb (stb's zlib; other PNG bytes, the same pixels, and the golden
# hashes are of pixels). Tests run through qemu-riscv64 (CTest uses CMAKE_CROSSCOMPILING_EMULATOR).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR riscv64)
set(CMAKE_C_COMPILER riscv64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER riscv64-linux-gnu-g++)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-riscv64 -L /usr/riscv64-linux-gnu)
set(FACETEX_CROSS_TRIPLE riscv64-linux-gnu)
set(FACETEX_CROSS_DEFLATE "")
include(${CMAKE_CURRENT_LIST_DIR}/cross-linux-common.cmake)
