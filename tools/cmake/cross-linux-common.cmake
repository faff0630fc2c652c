# The part every Linux cross toolchain file of tools/cmake shares (included by them after they set
# CMAKE_SYSTEM_NAME/PROCESSOR, the compilers and the emulator). Inputs:
#   FACETEX_CROSS_TRIPLE   the GNU triplet, e.g. aarch64-linux-gnu (its sysroot is /usr/TRIPLE)
#   FACETEX_CROSS_DEFLATE  Debian's architecture name whose libdeflate-dev tools/determinism-matrix extracts into
#                          /opt/facetex-cross/ARCH (not installed); empty: none (configure -DFACETEX_PNG_ZLIB=stb)
#   FACETEX_CROSS_LIBDIR   the library folder's triplet there (default FACETEX_CROSS_TRIPLE; i386-linux-gnu for i686)
set(CMAKE_FIND_ROOT_PATH /usr/${FACETEX_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# The header-only dependencies through a folder of links (cross-include.cmake).
include(${CMAKE_CURRENT_LIST_DIR}/cross-include.cmake)
# libdeflate (the PNGs' zlib streams): its header through the same folder, its static library so the emulator
# needs no foreign libdeflate.so.
if(FACETEX_CROSS_DEFLATE)
  if(NOT FACETEX_CROSS_LIBDIR)
    set(FACETEX_CROSS_LIBDIR ${FACETEX_CROSS_TRIPLE})
  endif()
  if(NOT EXISTS ${_xinc}/libdeflate.h)
    file(CREATE_LINK /usr/include/libdeflate.h ${_xinc}/libdeflate.h SYMBOLIC)
  endif()
  set(FACETEX_DEFLATE_INCLUDE ${_xinc} CACHE PATH "" FORCE)
  set(FACETEX_DEFLATE_LIBRARY
      /opt/facetex-cross/${FACETEX_CROSS_DEFLATE}/usr/lib/${FACETEX_CROSS_LIBDIR}/libdeflate.a CACHE FILEPATH "" FORCE)
endif()
