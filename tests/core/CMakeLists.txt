# Native checks of the core without an OS (FACETEX_CORE_ONLY; src/core/core.cmake): the C API example's golden
# render through the core built here, the arena's exhaustion and error paths, and the symbols the core
# library needs (no threads, no file system, no heap, no exceptions).
add_executable(core_head ${CMAKE_CURRENT_SOURCE_DIR}/core_head.c ${PROJECT_SOURCE_DIR}/tools/baremetal/head_demo.c)
# The program (not the core) reads files and decodes textures: stb_image and threads (the stack measurement).
find_path(FACETEX_STB_INCLUDE stb_image.h PATH_SUFFIXES stb)
find_package(Threads REQUIRED)
target_include_directories(core_head PRIVATE ${PROJECT_SOURCE_DIR}/tools/baremetal)
target_include_directories(core_head SYSTEM PRIVATE ${FACETEX_STB_INCLUDE})
target_link_libraries(core_head PRIVATE facetex_core facetex_flags Threads::Threads m)
set_target_properties(core_head PROPERTIES LINKER_LANGUAGE CXX C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)

add_executable(core_arena ${CMAKE_CURRENT_SOURCE_DIR}/core_arena.c ${PROJECT_SOURCE_DIR}/tools/baremetal/head_demo.c)
target_include_directories(core_arena PRIVATE ${PROJECT_SOURCE_DIR}/tools/baremetal)
target_link_libraries(core_arena PRIVATE facetex_core facetex_flags)
set_target_properties(core_arena PROPERTIES LINKER_LANGUAGE CXX C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)

# The manifest's rows for the C example's render (tools/example-c), read at configure time.
set(_manifest ${PROJECT_SOURCE_DIR}/reference/manifest.tsv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_manifest})
file(STRINGS ${_manifest} _rows REGEX "^capi/example_c_head_128(#depth)?\t")
foreach(_row ${_rows})
  string(REPLACE "\t" ";" _f "${_row}")
  list(GET _f 0 _name)
  list(GET _f 4 _hash)
  if(_name STREQUAL "capi/example_c_head_128")
    set(_want_rgba ${_hash})
  else()
    set(_want_depth ${_hash})
  endif()
endforeach()
if(NOT _want_rgba OR NOT _want_depth)
  message(FATAL_ERROR "reference/manifest.tsv has no capi/example_c_head_128 rows")
endif()

# The golden case through the core: the same bytes as the full build (both planes), in a 4 MiB arena.
add_test(NAME core_golden_example_c_head_128
         COMMAND core_head --size 128 --arena 4194304 --expect ${_want_rgba} ${_want_depth})
add_test(NAME core_arena COMMAND core_arena)
add_test(NAME core_symbols
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:facetex_core>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
