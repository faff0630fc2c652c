# tools/baremetal (SPEC.md §8.8, README "Bare metal"): the core without an OS (FACETEX_CORE_ONLY) cross compiled
# for the Cortex-M7 of QEMU's mps2-an500 board, and a program that renders the built-in procedural head through
# the C API into static buffers and prints the SHA-256 over semihosting. tools/baremetal/run builds and runs it:
#   cmake -S tools/baremetal -B build-baremetal -G Ninja -DCMAKE_TOOLCHAIN_FILE=tools/baremetal/arm-none-eabi.cmake
cmake_minimum_required(VERSION 3.25)
project(facetex_baremetal LANGUAGES C CXX ASM)

# GLM (header-only) from the host's libglm-dev, through a folder holding only it: the host's /usr/include must
# not be on the cross compiler's path.
find_path(FACETEX_HOST_GLM glm/glm.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/glm-include)
file(CREATE_LINK ${FACETEX_HOST_GLM}/glm ${CMAKE_BINARY_DIR}/glm-include/glm SYMBOLIC)
set(FACETEX_GLM_INCLUDE ${CMAKE_BINARY_DIR}/glm-include CACHE PATH "GLM for the cross build" FORCE)
set(FACETEX_CORE_ONLY ON CACHE BOOL "" FORCE)
set(FACETEX_BUILD_TESTS OFF CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. facetex)

# The sizes rendered, in order (the first must be 128: its hashes are the manifest's capi/example_c_head_128).
set(FACETEX_BAREMETAL_SIZES "128" CACHE STRING "comma-separated render sizes of the bare-metal program")
add_executable(facetex_baremetal main.c startup.c head_demo.c throw_stubs.cpp)
target_link_libraries(facetex_baremetal PRIVATE facetex_core facetex_flags)
target_compile_definitions(facetex_baremetal PRIVATE HEAD_SIZES=${FACETEX_BAREMETAL_SIZES})
# tools/footprint only: also the Lee Perry-Smith head of the shared data, its OBJ text in the image's constants
# and its texture (raw bytes, decoded on the host by tests/core/core_head --dump-texture) in the 16 MiB RAM.
set(FACETEX_BAREMETAL_LPS_OBJ "" CACHE FILEPATH "OBJ file embedded for the footprint run (empty: none)")
set(FACETEX_BAREMETAL_LPS_TEXTURE "" CACHE FILEPATH "its texture as raw 8-bit pixels")
set(FACETEX_BAREMETAL_LPS_TEXTURE_SIZE "1024,1024,3" CACHE STRING "width,height,channels of that texture")
if(FACETEX_BAREMETAL_LPS_OBJ)
  configure_file(lps_blob.S.in ${CMAKE_CURRENT_BINARY_DIR}/lps_blob.S @ONLY)
  target_sources(facetex_baremetal PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/lps_blob.S)
  set_property(SOURCE ${CMAKE_CURRENT_BINARY_DIR}/lps_blob.S APPEND PROPERTY OBJECT_DEPENDS
               ${FACETEX_BAREMETAL_LPS_OBJ} ${FACETEX_BAREMETAL_LPS_TEXTURE})
  target_compile_definitions(facetex_baremetal PRIVATE HAVE_LPS=1 LPS_TEXTURE_SIZE=${FACETEX_BAREMETAL_LPS_TEXTURE_SIZE})
endif()
set_target_properties(facetex_baremetal PROPERTIES LINKER_LANGUAGE CXX SUFFIX .elf C_STANDARD 99)
target_link_options(facetex_baremetal PRIVATE -nostartfiles --specs=nosys.specs -fno-exceptions -fno-rtti
  -T${CMAKE_CURRENT_SOURCE_DIR}/mps2-an500.ld -Wl,--gc-sections -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/facetex_baremetal.map)
set_property(TARGET facetex_baremetal APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an500.ld)
