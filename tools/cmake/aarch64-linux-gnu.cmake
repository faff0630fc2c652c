# Cross toolchain for the determinism matrix's aarch64 leg (Debian g++-aarch64-linux-gnu + qemu-user):
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=tools/cmake/aarch64-linux-gnu.cmake
# Tests then run through qemu-aarch64 (CTest uses CMAKE_CROSSCOMPILING_EMULATOR).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# The header-only dependencies (GLM, stb, Catch2) are architecture independent, but adding the host's
# /usr/include to a cross compile would mix in the host's glibc headers, so they are reached through a
# folder that holds links to just those three.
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
# libdeflate (the PNGs' zlib streams) from Debian's libdeflate-dev:arm64, extracted by tools/determinism-matrix
# (not installed): its header through the same folder, its static library so qemu needs no arm64 libdeflate.so.
if(NOT EXISTS ${_xinc}/libdeflate.h)
  file(CREATE_LINK /usr/include/libdeflate.h ${_xinc}/libdeflate.h SYMBOLIC)
endif()
set(FACETEX_DEFLATE_INCLUDE ${_xinc} CACHE PATH "" FORCE)
set(FACETEX_DEFLATE_LIBRARY /opt/facetex-cross/arm64/usr/lib/aarch64-linux-gnu/libdeflate.a CACHE FILEPATH "" FORCE)
