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
set(CMAKE_FIND_ROOT_PATH /usr/arm-linux-gnueabihf)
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
# libdeflate from Debian's libdeflate-dev:armhf, extracted by tools/determinism-matrix (not installed).
if(NOT EXISTS ${_xinc}/libdeflate.h)
  file(CREATE_LINK /usr/include/libdeflate.h ${_xinc}/libdeflate.h SYMBOLIC)
endif()
set(FACETEX_DEFLATE_INCLUDE ${_xinc} CACHE PATH "" FORCE)
set(FACETEX_DEFLATE_LIBRARY /opt/facetex-cross/armhf/usr/lib/arm-linux-gnueabihf/libdeflate.a CACHE FILEPATH "" FORCE)
