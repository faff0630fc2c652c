# The C API example (main.c, C99) against an INSTALLED facetex (find_package(facetex CONFIG)). .ci/run builds it
# with gcc and clang, -std=c99 -Wall -Wextra -Werror -pedantic:
#   cmake --install build --prefix /tmp/fx && cmake -S tools/example-c -B /tmp/exc -DCMAKE_PREFIX_PATH=/tmp/fx
# libfacetex is C++17: a static libfacetex needs the C++ runtime on a C program's link line. The exported
# facetex::facetex target adds it when the consumer links as C ($<LINK_LANGUAGE:C>: -lstdc++ -lm with g++/clang++;
# FACETEX_CXX_RUNTIME in the top-level CMakeLists.txt), so this project enables C only; pkg-config --libs facetex
# lists the same libraries.
cmake_minimum_required(VERSION 3.25)
project(facetex_example_c C)
find_package(facetex CONFIG REQUIRED)
add_executable(example-c main.c)
set_target_properties(example-c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(example-c PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(example-c PRIVATE facetex::facetex)
