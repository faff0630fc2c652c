# tools/: benchmarks (facetex-bench, run through `facetex bench`), reference generators, GL variant.
# Peers (OpenCV, tinyobjloader) are linked here only when found; the library never depends on them.

# The GL variant and oracle harness (tools/gl), only when EGL + OpenGL are found (glvnd's libOpenGL, Debian
# libopengl-dev, or else libGL from libgl-dev: both export the GL 4.5 entry points).
find_package(OpenGL QUIET COMPONENTS EGL)
if(TARGET OpenGL::OpenGL)
  set(FACETEX_GL_LIBRARY OpenGL::OpenGL)
elseif(TARGET OpenGL::GL)
  set(FACETEX_GL_LIBRARY OpenGL::GL)
endif()
if(OpenGL_EGL_FOUND AND FACETEX_GL_LIBRARY)
  set(FACETEX_HAVE_GL ON)
  if(FACETEX_BUILD_TESTS)
    enable_testing()  # tools/gl adds the `oracle` CTest test; this folder's CTestTestfile must exist for it
  endif()
  add_subdirectory(gl)
else()
  message(STATUS "facetex: EGL/OpenGL not found, tools/gl (facetex-gl, facetex-oracle) not built")
endif()
# The WebGL2 backend's CPU half (tools/webgl, SPEC.md §7.8): always built, it needs no GL; its CTest test
# `webgl_chromium` needs this folder's CTestTestfile too.
if(FACETEX_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(webgl)
file(GLOB FACETEX_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
add_executable(facetex_bench ${FACETEX_BENCH_SOURCES})
set_target_properties(facetex_bench PROPERTIES OUTPUT_NAME facetex-bench RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(facetex_bench PRIVATE facetex facetex_flags)
target_include_directories(facetex_bench PRIVATE ${CMAKE_SOURCE_DIR}/src/raster)
if(OpenCV_FOUND)
  target_compile_definitions(facetex_bench PRIVATE FACETEX_HAVE_OPENCV=1)
  target_link_libraries(facetex_bench PRIVATE ${OpenCV_LIBS})
  target_include_directories(facetex_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
if(TINYOBJ_FOUND)
  target_compile_definitions(facetex_bench PRIVATE FACETEX_HAVE_TINYOBJ=1)
  target_link_libraries(facetex_bench PRIVATE PkgConfig::TINYOBJ)
endif()
if(FACETEX_HAVE_GL)
  target_compile_definitions(facetex_bench PRIVATE FACETEX_HAVE_GL=1)
  target_link_libraries(facetex_bench PRIVATE facetex_gl)
endif()
install(TARGETS facetex_bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# fast_obj (thisistherk/fast_obj, a one-header OBJ parser) as the whole-process peer of `facetex bench obj`:
# -DFACETEX_PEER_FAST_OBJ=DIR names a folder holding fast_obj.h, fetched outside the repository (e.g. /tmp).
# Our driver tools/peers/fast_obj_info.c is compiled against it into facetex-peer-fast-obj, which the bench
# times as a process beside `facetex obj-info`. Empty (the default): nothing is built.
set(FACETEX_PEER_FAST_OBJ "" CACHE PATH "folder with fast_obj.h: build facetex-peer-fast-obj for `facetex bench obj`")
if(FACETEX_PEER_FAST_OBJ)
  if(NOT EXISTS "${FACETEX_PEER_FAST_OBJ}/fast_obj.h")
    message(FATAL_ERROR "FACETEX_PEER_FAST_OBJ=${FACETEX_PEER_FAST_OBJ}: no fast_obj.h there")
  endif()
  add_executable(facetex_peer_fast_obj ${CMAKE_CURRENT_SOURCE_DIR}/peers/fast_obj_info.c)
  set_target_properties(facetex_peer_fast_obj PROPERTIES OUTPUT_NAME facetex-peer-fast-obj
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  target_include_directories(facetex_peer_fast_obj SYSTEM PRIVATE ${FACETEX_PEER_FAST_OBJ})
  target_compile_definitions(facetex_bench PRIVATE
                             FACETEX_PEER_FAST_OBJ_BIN="$<TARGET_FILE:facetex_peer_fast_obj>")
  add_dependencies(facetex_bench facetex_peer_fast_obj)
endif()

# Generators of reference vectors from OpenCV (tools/gen/*.cpp, one executable each), only with OpenCV.
file(GLOB FACETEX_GEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen/*.cpp)
if(OpenCV_FOUND)
  foreach(src ${FACETEX_GEN_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE facetex facetex_flags ${OpenCV_LIBS})
    target_include_directories(${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  endforeach()
endif()

# libFuzzer targets, only with -DFACETEX_FUZZ=ON and clang (tools/fuzz/CMakeLists.txt).
if(FACETEX_FUZZ)
  add_subdirectory(fuzz)
endif()

# The interactive viewer's window (facetex view execs facetex-viewer): only where OpenGL and GLUT are found,
# so the library, the CLI and the tests never need a window system.
find_package(OpenGL QUIET)
find_package(GLUT QUIET)
if(OPENGL_FOUND AND GLUT_FOUND)
  add_subdirectory(viewer)
else()
  message(STATUS "facetex-viewer: not built (needs OpenGL and GLUT: apt-get install freeglut3-dev)")
endif()
