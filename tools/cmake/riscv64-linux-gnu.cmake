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
set(CMAKE_FIND_ROOT_PATH /usr/riscv64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# The header-only dependencies through a folder of links, as in aarch64-linux-gnu.cmake.
set(_xinc ${CMAKE_BINARY_DIR}/cross-include)
file(MAKE_DIRECTORY ${_xinc})
foreach(_d glm stb catch2)
  if(NOT EXISTS ${_xinc}/${_d})
    file(CREATE_LINK /usr/include/${_d} ${_xinc}/${_d} SYMBOLIC)
  endif()
endforeach()
set(FACETEX_GLM_INCLUDE ${_xinc} CACHE PATH "" FORCE)
set(FACETEX_STB_INCLUDE ${_xinc}/stb CACHE PATH "" FORCE)
set(FACETEX_CATCH2_INCLUDE ${_xinc} CACHE PATH "" FORCE)
set(FACETEX_CATCH_CMAKE_DIR /usr/lib/cmake/Catch2 CACHE PATH "" FORCE)
