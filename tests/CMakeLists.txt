# One Catch2 executable per stage: tests/test_<stage>.cpp and tests/test_<stage>_*.cpp build test_<stage>,
# whose tests carry the CTest label <stage> (ctest -L obj).
# Catch2 v2 is header-only: find the header (not the package config, which hard-codes /usr/include and
# would break the aarch64 cross build) and Catch.cmake for catch_discover_tests.
find_path(FACETEX_CATCH2_INCLUDE catch2/catch.hpp)
find_path(FACETEX_CATCH_CMAKE_DIR Catch.cmake PATHS /usr/lib/cmake/Catch2 /usr/share/cmake/Catch2 NO_CMAKE_FIND_ROOT_PATH)
if(NOT FACETEX_CATCH2_INCLUDE OR NOT FACETEX_CATCH_CMAKE_DIR)
  message(FATAL_ERROR "Catch2 v2 not found: install the Debian package 'catch2' (apt-get install catch2)")
endif()
list(APPEND CMAKE_MODULE_PATH ${FACETEX_CATCH_CMAKE_DIR})
include(Catch)
add_library(facetex_catch2 INTERFACE)
target_include_directories(facetex_catch2 SYSTEM INTERFACE ${FACETEX_CATCH2_INCLUDE})

add_library(facetex_test_support STATIC test_main.cpp test_support.cpp)
target_link_libraries(facetex_test_support PUBLIC facetex facetex_catch2 facetex_flags)
target_include_directories(facetex_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The test sources' optimisation (not the library's, which keeps the build's level). FACETEX_TEST_OPT empty (the
# default): -O1 in optimised builds (Release/RelWithDebInfo/MinSizeRel), the build's level otherwise; else the
# flag given, in every build (the sanitizer leg of tools/determinism-matrix gives -O0). The tests spend their time
# in the library, and a Catch2 test file compiles far faster at a low level (measured: g++ test_obj.cpp 7.7 s at
# -O1 vs 18.1 s at -O3; clang++ with ASan+UBSan test_job.cpp 8.6 s at -O0 vs 32.2 s at -O1) — a third to a half
# of each CI leg's build. The last -O on the command line wins, so these follow the build type's flags.
set(FACETEX_TEST_OPT "" CACHE STRING "optimisation flag of the test sources, e.g. -O0 (empty: -O1 in optimised builds)")
if(FACETEX_TEST_OPT)
  target_compile_options(facetex_test_support PUBLIC ${FACETEX_TEST_OPT})
else()
  target_compile_options(facetex_test_support PUBLIC
    $<$<OR:$<CONFIG:Release>,$<CONFIG:RelWithDebInfo>,$<CONFIG:MinSizeRel>>:-O1>)
endif()
# Catch2's runner (test_main.cpp holds its whole implementation) at -O0 and without sanitizers in every build: it
# is the slowest file of the suite to compile (clang -O1 ASan+UBSan 82 s, g++ -O3 37 s; -O0 plain 15-21 s), and
# neither its speed nor its memory safety is what the suite checks (the library and the test files keep theirs).
set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS "-O0;-fno-sanitize=all")
target_compile_definitions(facetex_test_support PUBLIC
  FACETEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FACETEX_SHARED_DATA_DEFAULT="${FACETEX_SHARED_DATA}"
  FACETEX_CLI_PATH="$<TARGET_FILE:facetex_cli>")
# FACETEX_TEST_CLI_IN_PROCESS: run_cli calls the CLI's run_main inside the test process (its stdout and stderr
# captured to files, its exit status returned) instead of fork + exec of the built facetex. For targets where a
# test cannot start the CLI (wasm32 has no fork at all) or where each start is a whole emulator start (qemu-user).
# Same test programs, same golden checks; the CLI objects are linked into every test program
# (tools/determinism-matrix's i686, armhf, riscv64 and wasm32 legs turn it on; a native build keeps the real process).
option(FACETEX_TEST_CLI_IN_PROCESS "tests run the CLI inside the test process (no fork/exec)" OFF)
if(FACETEX_TEST_CLI_IN_PROCESS)
  # The built facetex is then not needed by any test (FACETEX_CLI_PATH is only argv[0]), so not built for them.
  target_compile_definitions(facetex_test_support PRIVATE FACETEX_CLI_IN_PROCESS=1)
  target_link_libraries(facetex_test_support PUBLIC facetex_scene)
  target_include_directories(facetex_test_support PRIVATE ${CMAKE_SOURCE_DIR}/src/cli)
else()
  add_dependencies(facetex_test_support facetex_cli)
endif()
set(_emu "")
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  # qemu-user does not follow exec(): tests start the CLI through the emulator themselves.
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _emu)
  target_compile_definitions(facetex_test_support PRIVATE FACETEX_CLI_EMULATOR="${_emu}")
endif()

file(GLOB FACETEX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER FACETEX_TEST_SOURCES EXCLUDE REGEX "/test_(main|support)\\.cpp$")  # facetex_test_support's
# FACETEX_TEST_GOLDEN_ONLY: one program, test_golden, of the test files that check golden cases (those calling
# check_reference), instead of a program per stage: what tools/determinism-matrix's golden-only legs build and
# run (ctest -R golden). Measured on a 2-core machine: those 12 files are 5.3k of the 12.1k lines of their stages'
# test files, and one static link replaces ten.
option(FACETEX_TEST_GOLDEN_ONLY "build only test_golden: the test files that check golden cases" OFF)
if(FACETEX_TEST_GOLDEN_ONLY)
  set(_golden_sources "")
  foreach(src ${FACETEX_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    file(STRINGS ${src} _calls REGEX "check_reference")
    if(_calls)
      list(APPEND _golden_sources ${src})
      if(name STREQUAL "test_capi")
        list(APPEND _golden_sources ${CMAKE_CURRENT_SOURCE_DIR}/capi_c_compile.c)
        set_source_files_properties(capi_c_compile.c PROPERTIES COMPILE_OPTIONS "-std=c99;-Wall;-Wextra;-Werror;-pedantic")
      endif()
    endif()
  endforeach()
  add_executable(test_golden ${_golden_sources})
  target_link_libraries(test_golden PRIVATE facetex_test_support)
  if(FACETEX_TEST_CLI_IN_PROCESS)
    target_link_libraries(test_golden PRIVATE facetex_cli_objects)
  endif()
  catch_discover_tests(test_golden EXTRA_ARGS -w NoTests PROPERTIES LABELS golden
    ENVIRONMENT "FACETEX_SHARED_DATA=${FACETEX_SHARED_DATA}")
  return()
endif()
set(_stages "")
foreach(src ${FACETEX_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  # The GL variant's and the viewer window's tests drive executables built by tools/ (facetex-gl,
  # facetex-oracle, facetex-viewer). Without tools/ they are not compiled at all, so a build that leaves the
  # tools out (the sanitizer and determinism-matrix legs) has no such tests rather than ones passing on a
  # skip; with tools/, a missing EGL, GLUT or Xvfb is a skip on a workstation and a failure in CI.
  if(NOT FACETEX_BUILD_TOOLS AND (name STREQUAL "test_oracle" OR name STREQUAL "test_viewer_xvfb"))
    list(APPEND _left_out ${name})
    continue()
  endif()
  string(REGEX REPLACE "^test_([a-z0-9]+).*$" "\\1" stage ${name})
  list(APPEND _stages ${stage})
  list(APPEND _stage_sources_${stage} ${src})
endforeach()
list(REMOVE_DUPLICATES _stages)
if(_left_out)
  list(JOIN _left_out " and " _left_out)
  message(STATUS "facetex: FACETEX_BUILD_TOOLS=OFF: ${_left_out} not built (they need tools/)")
endif()
foreach(stage ${_stages})
  add_executable(test_${stage} ${_stage_sources_${stage}})
  target_link_libraries(test_${stage} PRIVATE facetex_test_support)
  if(FACETEX_TEST_CLI_IN_PROCESS)
    target_link_libraries(test_${stage} PRIVATE facetex_cli_objects)
  endif()
  if(OpenCV_FOUND)
    target_compile_definitions(test_${stage} PRIVATE FACETEX_HAVE_OPENCV=1)
    target_link_libraries(test_${stage} PRIVATE ${OpenCV_LIBS})
    target_include_directories(test_${stage} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  endif()
  if(TINYOBJ_FOUND)
    target_compile_definitions(test_${stage} PRIVATE FACETEX_HAVE_TINYOBJ=1)
    target_link_libraries(test_${stage} PRIVATE PkgConfig::TINYOBJ)
  endif()
  # -w NoTests: a CTest test whose filter matches no Catch2 case fails (Catch2 would exit 0 without it).
  catch_discover_tests(test_${stage} EXTRA_ARGS -w NoTests PROPERTIES LABELS ${stage}
    ENVIRONMENT "FACETEX_SHARED_DATA=${FACETEX_SHARED_DATA}")
  string(APPEND _test_binaries "${stage}\t$<TARGET_FILE:test_${stage}>\n")
endforeach()

# test_cli's tests call the CLI's run_main in their own process too (tests/test_cli_in_process.cpp: re-entrancy).
if(TARGET test_cli AND NOT FACETEX_TEST_CLI_IN_PROCESS)
  target_link_libraries(test_cli PRIVATE facetex_cli_objects)
endif()

# The scene files and the native verdict live in facetex_scene (src/cli/scene/), outside the library.
foreach(_t test_scene test_oracle)
  if(TARGET ${_t})
    target_link_libraries(${_t} PRIVATE facetex_scene)
  endif()
endforeach()

# The Khronos glTF-Validator for tests/test_obj_gltf.cpp (npm package gltf-validator, run with node): its
# package folder, e.g. /tmp/facetex-node/node_modules/gltf-validator; empty = the test skips (the environment
# variable FACETEX_GLTF_VALIDATOR, when set, wins). Never fetched by the build: npm is not reachable in CI.
set(FACETEX_GLTF_VALIDATOR "" CACHE PATH "gltf-validator package folder for the glTF tests (optional)")
if(TARGET test_obj)
  target_compile_definitions(test_obj PRIVATE FACETEX_GLTF_VALIDATOR_DEFAULT="${FACETEX_GLTF_VALIDATOR}")
endif()

# Both sides listed and compared: every Catch2 case is exactly one CTest test, every CTest test runs with
# -w NoTests, and no test name holds ';' ',' '[' or ']' (tests/check_test_list.cmake).
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test-binaries.txt CONTENT "${_test_binaries}")
add_test(NAME catch2_list_matches_ctest
         COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DLIST=${CMAKE_CURRENT_BINARY_DIR}/test-binaries.txt
                 -DTESTFILE=${CMAKE_CURRENT_BINARY_DIR}/CTestTestfile.cmake
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/test-list-check "-DEMULATOR=${_emu}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_list.cmake)
# tools/determinism-matrix's cross-leg check on fabricated rows: a missing or differing golden case fails.
add_test(NAME determinism_matrix_compare COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_matrix_compare.sh)
set_tests_properties(catch2_list_matches_ctest determinism_matrix_compare PROPERTIES LABELS suite)

# The C API's header as C99 (tests/capi_c_compile.c): compiled by the build's C compiler into test_capi (whose
# tests call its C function), and by gcc and clang on their own, each -std=c99 -Wall -Wextra -Werror -pedantic,
# as CTest tests (a compiler that is not installed has no such test; .ci/run also builds tools/example-c with both).
if(TARGET test_capi)
  target_sources(test_capi PRIVATE capi_c_compile.c)
  set_source_files_properties(capi_c_compile.c PROPERTIES COMPILE_OPTIONS "-std=c99;-Wall;-Wextra;-Werror;-pedantic")
  foreach(_cc gcc clang)
    find_program(FACETEX_${_cc}_FOR_C_API ${_cc})
    if(FACETEX_${_cc}_FOR_C_API AND NOT CMAKE_CROSSCOMPILING)
      add_test(NAME capi_header_c99_${_cc}
               COMMAND ${FACETEX_${_cc}_FOR_C_API} -std=c99 -Wall -Wextra -Werror -pedantic -fsyntax-only
                       -I${CMAKE_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/capi_c_compile.c)
      set_tests_properties(capi_header_c99_${_cc} PROPERTIES LABELS capi)
    endif()
  endforeach()
endif()
