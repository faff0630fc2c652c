cmake_minimum_required(VERSION 3.25)
project(facetex VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Reference implementation: texture a face mesh from three green-screen photos")

# ---------------------------------------------------------------------------------------------------
# Options
# ---------------------------------------------------------------------------------------------------
option(BUILD_SHARED_LIBS "Build libfacetex as a shared library" OFF)
option(FACETEX_WERROR "Treat warnings as errors" OFF)
option(FACETEX_BUILD_TESTS "Build the Catch2 test suite" ON)
option(FACETEX_BUILD_TOOLS "Build tools/ (benchmarks, reference generators)" ON)
option(FACETEX_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(FACETEX_DLIB "Build facetex landmarks / landmark-map with dlib when it is installed" ON)
option(FACETEX_CORE_ONLY "Build only the core without an OS (src/core/core.cmake, SPEC.md §8.8): no threads, no file system, no stb, no exceptions, no RTTI, the caller's arena" OFF)
set(FACETEX_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")
set(FACETEX_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the shared test data (tests skip when it is absent)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

# ---------------------------------------------------------------------------------------------------
# Determinism: these flags are part of the product (SPEC.md, "Conventions"). No fast-math anywhere;
# no FMA contraction, so a*b+c is two IEEE roundings on every compiler; SSE2 arithmetic, never x87.
# ---------------------------------------------------------------------------------------------------
add_library(facetex_flags INTERFACE)
target_compile_options(facetex_flags INTERFACE
  -ffp-contract=off -fno-fast-math
  $<$<STREQUAL:${CMAKE_SYSTEM_PROCESSOR},i686>:-msse2 -mfpmath=sse>
  -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${FACETEX_WERROR}>:-Werror>)
if(FACETEX_SANITIZE)
  string(REPLACE "," ";" _san "${FACETEX_SANITIZE}")
  string(REPLACE ";" "," _san "${_san}")
  target_compile_options(facetex_flags INTERFACE -fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # GCC's -Wmaybe-uninitialized is unreliable on sanitizer-instrumented code (it fires inside libstdc++'s
  # <regex>, which Catch2 includes); the non-sanitized builds keep it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(facetex_flags INTERFACE -Wno-maybe-uninitialized)
  endif()
  target_link_options(facetex_flags INTERFACE -fsanitize=${_san})
endif()

# 32-bit Linux targets (the matrix's i686 and armhf legs): 64-bit file offsets and inode numbers, so stat,
# readdir and pread work on files over 2 GiB and on file systems whose inode numbers exceed 32 bits (without it
# readdir fails with EOVERFLOW there: seen under qemu-i386, where every directory listing of the tests was empty).
if(CMAKE_SIZEOF_VOID_P EQUAL 4 AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_compile_definitions(_FILE_OFFSET_BITS=64)
endif()

# The core without an OS is a build of its own (its sources, flags and native checks: src/core/core.cmake).
if(FACETEX_CORE_ONLY)
  include(${CMAKE_CURRENT_SOURCE_DIR}/src/core/core.cmake)
  return()
endif()

# ---------------------------------------------------------------------------------------------------
# Dependencies: Debian 12 packages only.
# ---------------------------------------------------------------------------------------------------
find_path(FACETEX_GLM_INCLUDE glm/glm.hpp)
if(NOT FACETEX_GLM_INCLUDE)
  message(FATAL_ERROR "GLM not found: install the Debian package 'libglm-dev' (apt-get install libglm-dev)")
endif()
find_path(FACETEX_STB_INCLUDE stb_image.h PATH_SUFFIXES stb)
if(NOT FACETEX_STB_INCLUDE)
  message(FATAL_ERROR "stb not found: install the Debian package 'libstb-dev' (apt-get install libstb-dev)")
endif()
# libdeflate compresses the PNGs' zlib streams (src/base/png_deflate.cpp, SPEC.md §0.6): several times faster
# than stb_image_write's built-in zlib, which was most of `facetex texture`'s time. Required, not optional: a
# build without it would write other PNG bytes. Linked by name for the installed package's consumers.
# FACETEX_PNG_ZLIB=stb is for targets Debian 12 has no libdeflate for (the determinism matrix's riscv64 and wasm32
# legs): stb_image_write's own zlib then writes the IDAT stream. Other PNG bytes, the same pixels, and the
# reference hashes are of decoded pixels (SPEC.md §0.2, §0.6), so such a build still checks every golden case.
set(FACETEX_PNG_ZLIB "libdeflate" CACHE STRING "the PNGs' zlib stream: libdeflate (the product) or stb (targets without libdeflate)")
set_property(CACHE FACETEX_PNG_ZLIB PROPERTY STRINGS libdeflate stb)
if(FACETEX_PNG_ZLIB STREQUAL "libdeflate")
  find_path(FACETEX_DEFLATE_INCLUDE libdeflate.h)
  find_library(FACETEX_DEFLATE_LIBRARY deflate)
  if(NOT FACETEX_DEFLATE_INCLUDE OR NOT FACETEX_DEFLATE_LIBRARY)
    message(FATAL_ERROR "libdeflate not found: install the Debian package 'libdeflate-dev' (apt-get install libdeflate-dev)")
  endif()
elseif(FACETEX_PNG_ZLIB STREQUAL "stb")
  message(STATUS "facetex: FACETEX_PNG_ZLIB=stb: PNGs compressed by stb_image_write's zlib (other file bytes than the product's, the same pixels)")
  set(FACETEX_DEFLATE_INCLUDE "")
  set(FACETEX_DEFLATE_LIBRARY "")
else()
  message(FATAL_ERROR "FACETEX_PNG_ZLIB: expected libdeflate or stb, got '${FACETEX_PNG_ZLIB}'")
endif()
if(EMSCRIPTEN)
  # wasm32 without pthreads (tools/cmake/wasm32-emscripten.cmake): std::thread compiles but cannot start, and the
  # pool then runs every loop on the caller (parallel.hpp), so there is nothing to link.
  add_library(Threads::Threads INTERFACE IMPORTED)
else()
  find_package(Threads REQUIRED)
endif()

# ---------------------------------------------------------------------------------------------------
# Library: one folder per stage, src/<stage>/*.cpp (README "Reading the code"); src/cli/ is the CLI.
# ---------------------------------------------------------------------------------------------------
set(FACETEX_STAGES base obj segment camera blend raster texture fit job synth viewer capi)
set(FACETEX_LIB_SOURCES "")
foreach(stage ${FACETEX_STAGES})
  file(GLOB _stage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${stage}/*.cpp)
  list(APPEND FACETEX_LIB_SOURCES ${_stage_sources})
endforeach()
file(GLOB _stray CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.hpp)
if(_stray)
  message(FATAL_ERROR "facetex: source files outside a stage folder (move them into src/<stage>/): ${_stray}")
endif()
if(FACETEX_PNG_ZLIB STREQUAL "stb")
  list(REMOVE_ITEM FACETEX_LIB_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/base/png_deflate.cpp)
endif()
add_library(facetex ${FACETEX_LIB_SOURCES})
add_library(facetex::facetex ALIAS facetex)
target_include_directories(facetex
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${FACETEX_STB_INCLUDE} ${FACETEX_DEFLATE_INCLUDE})
target_include_directories(facetex SYSTEM PUBLIC $<BUILD_INTERFACE:${FACETEX_GLM_INCLUDE}>)
target_link_libraries(facetex PUBLIC Threads::Threads PRIVATE $<BUILD_INTERFACE:facetex_flags>
  $<BUILD_INTERFACE:${FACETEX_DEFLATE_LIBRARY}> $<INSTALL_INTERFACE:$<$<STREQUAL:${FACETEX_PNG_ZLIB},libdeflate>:deflate>>)
target_compile_definitions(facetex PRIVATE FACETEX_VERSION="${PROJECT_VERSION}"
  $<$<STREQUAL:${FACETEX_PNG_ZLIB},stb>:FACETEX_PNG_ZLIB_STB=1>)
set_target_properties(facetex PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# The C API (include/facetex/facetex.h) lets C programs link libfacetex, which is C++17: a static libfacetex then
# needs the C++ runtime, which the C compiler driver does not add. FACETEX_CXX_RUNTIME = the C++ compiler's
# implicit link libraries that the C compiler's lack (g++ and clang++ on Debian: stdc++ m). The exported target
# adds them when the consumer links as C ($<LINK_LANGUAGE:C>; a consumer with CXX enabled links with the C++
# driver anyway, since the package records the library's link language), and facetex.pc lists them (below).
set(FACETEX_CXX_RUNTIME ${CMAKE_CXX_IMPLICIT_LINK_LIBRARIES})
if(CMAKE_C_IMPLICIT_LINK_LIBRARIES AND FACETEX_CXX_RUNTIME)
  list(REMOVE_ITEM FACETEX_CXX_RUNTIME ${CMAKE_C_IMPLICIT_LINK_LIBRARIES})
endif()
list(REMOVE_DUPLICATES FACETEX_CXX_RUNTIME)
if(NOT BUILD_SHARED_LIBS)
  foreach(_lib ${FACETEX_CXX_RUNTIME})
    target_link_libraries(facetex INTERFACE "$<$<LINK_LANGUAGE:C>:${_lib}>")
  endforeach()
endif()

# ---------------------------------------------------------------------------------------------------
# CLI: src/cli/*.cpp; each command registers itself (src/cli/cli.hpp), no central switch.
# ---------------------------------------------------------------------------------------------------
# Scene files and the native verdict (src/cli/scene/, SPEC.md §7.4, §7.6): built once and linked by the CLI,
# the GL variant (facetex-gl --scene), the oracle harness and the scene tests. Not in the library: scene files
# hold the CLI's scene words (src/cli/scene_words.hpp), which the library never parses.
file(GLOB FACETEX_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/scene/*.cpp)
add_library(facetex_scene STATIC ${FACETEX_SCENE_SOURCES})
target_link_libraries(facetex_scene PUBLIC facetex PRIVATE facetex_flags)
target_include_directories(facetex_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/scene ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
# The commands and run_main (src/cli/cli.hpp) are an object library: the executable is them plus main.cpp, and with
# FACETEX_TEST_CLI_IN_PROCESS the test programs link the same objects and call run_main in their own process
# (objects, not an archive: each command registers itself from a static object that nothing else references).
file(GLOB FACETEX_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
list(REMOVE_ITEM FACETEX_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/main.cpp)
add_library(facetex_cli_objects OBJECT ${FACETEX_CLI_SOURCES})
target_link_libraries(facetex_cli_objects PUBLIC facetex_scene facetex PRIVATE facetex_flags)
target_include_directories(facetex_cli_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
target_compile_definitions(facetex_cli_objects PRIVATE FACETEX_VERSION="${PROJECT_VERSION}")
add_executable(facetex_cli src/cli/main.cpp)
set_target_properties(facetex_cli PROPERTIES OUTPUT_NAME facetex)
target_link_libraries(facetex_cli PRIVATE facetex_cli_objects facetex_scene facetex facetex_flags)

# ---------------------------------------------------------------------------------------------------
# Optional peers for tools and tests only (never for the library).
# ---------------------------------------------------------------------------------------------------
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV QUIET COMPONENTS core imgproc stitching)
  find_package(PkgConfig QUIET)
endif()
if(PkgConfig_FOUND)
  pkg_check_modules(TINYOBJ QUIET IMPORTED_TARGET tinyobjloader)
  # dlib (optional): `facetex landmarks` and `facetex landmark-map` (src/cli/cmd_landmarks.cpp) detect face
  # points with it; without it those commands say how to get it. The library never links it.
  if(FACETEX_DLIB)
    pkg_check_modules(DLIB QUIET IMPORTED_TARGET dlib-1)
  endif()
endif()
if(DLIB_FOUND)
  # dlib-1.pc lists its dependencies (BLAS, LAPACK, libpng, ...) as full library paths, which CMake keeps as
  # link options ahead of the objects; dlib's headers call BLAS directly, so they go after them as libraries.
  set(FACETEX_DLIB_DEPS "")
  foreach(item IN LISTS DLIB_LDFLAGS_OTHER)
    if(item MATCHES "\\.so$")
      list(APPEND FACETEX_DLIB_DEPS "${item}")
    endif()
  endforeach()
  target_link_libraries(facetex_cli_objects PUBLIC PkgConfig::DLIB ${FACETEX_DLIB_DEPS})
  target_compile_definitions(facetex_cli_objects PRIVATE FACETEX_HAVE_DLIB=1)
  message(STATUS "facetex: dlib ${DLIB_VERSION} found: facetex landmarks / landmark-map built with it")
endif()

if(FACETEX_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(FACETEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---------------------------------------------------------------------------------------------------
# Install: library, headers, CLI, CMake package (find_package(facetex CONFIG)) and pkg-config file.
# ---------------------------------------------------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS facetex EXPORT facetexTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS facetex_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/facetex DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT facetexTargets NAMESPACE facetex:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/facetex)
configure_package_config_file(tools/cmake/facetexConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/facetexConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/facetex)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/facetexConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/facetexConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/facetexConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/facetex)
# A static libfacetex needs -ldeflate on the consumer's link line (pkg-config --libs); a shared one only privately.
# Likewise the C++ runtime for C programs (FACETEX_CXX_RUNTIME above): on Libs for a static libfacetex, on
# Libs.private for a shared one (whose own dependencies name it).
set(FACETEX_PC_CXX_RUNTIME "")
foreach(_lib ${FACETEX_CXX_RUNTIME})
  if(_lib MATCHES "^[-/]")
    string(APPEND FACETEX_PC_CXX_RUNTIME " ${_lib}")
  else()
    string(APPEND FACETEX_PC_CXX_RUNTIME " -l${_lib}")
  endif()
endforeach()
if(BUILD_SHARED_LIBS)
  set(FACETEX_PC_LIBS "")
else()
  set(FACETEX_PC_LIBS " -ldeflate${FACETEX_PC_CXX_RUNTIME}")
endif()
configure_file(tools/cmake/facetex.pc.in ${CMAKE_CURRENT_BINARY_DIR}/facetex.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/facetex.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
