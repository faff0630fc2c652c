# The C API example (main.c, C99) against an INSTALLED facetex (find_package(facetex CONFIG)). .ci/run builds it
# with gcc and clang, -std=c99 -Wall -Wextra -Werror -pedantic:
#   cmake --install build --prefix /tmp/fx && cmake -S tools/example-c -B /tmp/exc -DCMAKE_PREFIX_PATH=/tmp/fx
# libfacetex is C++17: a static libfacetex needs the C++ runtime on the link line. The exported facetex::facetex
# target says so (IMPORTED_LINK_INTERFACE_LANGUAGES CXX), and CMake then links with the C++ driver, which is why
# this C program's project enables CXX too (no C++ source is compiled).
cmake_minimum_required(VERSION 3.25)
project(facetex_example_c C CXX)
find_package(facetex CONFIG REQUIRED)
add_executable(example-c main.c)
set_target_properties(example-c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(example-c PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(example-c PRIVATE facetex::facetex)
