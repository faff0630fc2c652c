# The header-only dependencies (GLM, stb, Catch2) of a cross build, included by the cross toolchain files
# (cross-linux-common.cmake, wasm32-emscripten.cmake). They are architecture independent, but adding the host's
# /usr/include to a cross compile would mix in the host's C library headers (glibc for the Linux targets, none of
# emscripten's musl), so they are reached through BUILD/cross-include, a folder of links to just those three.
# Sets _xinc (that folder: cross-linux-common.cmake adds libdeflate.h to it) and the FACETEX_*_INCLUDE cache paths.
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
