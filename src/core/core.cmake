# FACETEX_CORE_ONLY=ON (SPEC.md §8.8): the core the C API covers, for targets without an OS — no threads, no
# file system, no stb/libdeflate, -fno-exceptions -fno-rtti, every allocation from the caller's arena
# (src/core/arena.cpp, facetex_arena_init). Included by the top-level CMakeLists.txt instead of the full build;
# also the build of tools/baremetal (a cross toolchain file; FACETEX_GLM_INCLUDE given on the command line).
#
# The sources are listed by name (not globbed): the stages' files that the C API reaches, the C API itself and
# src/core/ (the inline parallel_for, the arena). Everything else of the library needs an OS or is not covered.
set(FACETEX_CORE_SOURCES
  base/common.cpp base/detmath.cpp base/sha256.cpp
  obj/obj.cpp obj/obj_assemble.cpp obj/obj_chunk.cpp obj/obj_float.cpp obj/obj_lex.cpp obj/obj_scan.cpp obj/obj_scan_avx2.cpp
  obj/obj_source.cpp obj/obj_triangulate.cpp obj/obj_write.cpp
  segment/color.cpp segment/threshold.cpp segment/segment.cpp segment/segment_steps.cpp
  blend/blend.cpp blend/blend_setup.cpp blend/pyramid.cpp
  raster/raster.cpp raster/raster_extended.cpp raster/raster_framebuffer.cpp raster/raster_matrix.cpp
  raster/raster_mip.cpp raster/raster_sampler.cpp raster/raster_scalar.cpp raster/raster_setup.cpp
  raster/raster_tables.cpp raster/raster_tile.cpp raster/raster_validate.cpp raster/raster_sse2.cpp raster/raster_avx2.cpp
  synth/head.cpp camera/camera.cpp
  capi/capi.cpp capi/capi_image.cpp capi/capi_mesh.cpp capi/capi_render.cpp
  core/parallel_inline.cpp core/arena.cpp)
list(TRANSFORM FACETEX_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/src/)

if(NOT FACETEX_GLM_INCLUDE)
  find_path(FACETEX_GLM_INCLUDE glm/glm.hpp)
endif()
if(NOT FACETEX_GLM_INCLUDE)
  message(FATAL_ERROR "GLM not found: install the Debian package 'libglm-dev' (or pass -DFACETEX_GLM_INCLUDE=DIR)")
endif()

add_library(facetex_core STATIC ${FACETEX_CORE_SOURCES})
add_library(facetex::core ALIAS facetex_core)
target_include_directories(facetex_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(facetex_core SYSTEM PUBLIC ${FACETEX_GLM_INCLUDE})
target_compile_definitions(facetex_core PUBLIC FACETEX_CORE_ONLY=1 PRIVATE FACETEX_VERSION="${PROJECT_VERSION}")
target_compile_options(facetex_core PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>)
target_link_libraries(facetex_core PRIVATE facetex_flags)

# The native checks (not when cross compiling: tools/baremetal runs its own under qemu).
if(NOT CMAKE_CROSSCOMPILING AND FACETEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/tests/core ${CMAKE_CURRENT_BINARY_DIR}/tests-core)
endif()
