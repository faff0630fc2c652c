# Toolchain for the determinism matrix's wasm32 leg (Debian `emscripten` 3.1.6 + `node-acorn`; run with node):
#   cmake -S . -B build-wasm32 -DCMAKE_TOOLCHAIN_FILE=tools/cmake/wasm32-emscripten.cmake -DFACETEX_PNG_ZLIB=stb \
#         -DFACETEX_TEST_CLI_IN_PROCESS=ON
# Emscripten's own platform file, then what facetex needs on top (each measured on Debian 12, emscripten 3.1.6, node 20):
# * -fexceptions (compile and link): emscripten disables C++ exception catching by default; facetex reports
#   errors as values but the CLI and Catch2 catch exceptions (std::bad_alloc, parse errors).
# * no pthreads: the library's pool cannot create a thread and runs every loop on the caller (parallel.hpp),
#   the same bytes; FACETEX_THREADS only names the count asked for.
# * -sNODERAWFS=1: the program sees the real file system (the source tree's manifest, ../shared/data, /tmp).
# * -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=4GB: the LPS bakes need hundreds of MB; -sTOTAL_STACK=16MB, so
#   -sINITIAL_MEMORY=64MB (wasm-ld: the initial memory must hold the stack and the data: 16.2 MB were needed).
# * -sEXIT_RUNTIME=1: main's return value is node's exit status (CTest reads it).
# * linking at -O2 runs emscripten's JS optimizer under node, which needs Debian's node-acorn on NODE_PATH
#   (/usr/share/nodejs): the link step runs through `env NODE_PATH=...`.
# * node 20 needs --no-experimental-fetch to load the .wasm next to the .js (its fetch() refuses file: URLs).
# * --pre-js wasm32-env.js: node's environment becomes the program's (emscripten's is fixed otherwise, and the
#   tests read FACETEX_UPDATE_REFERENCE, FACETEX_SHARED_DATA and FACETEX_THREADS from it).
# No libdeflate for wasm32 in Debian: configure with -DFACETEX_PNG_ZLIB=stb (the golden hashes are of pixels).
set(EMSCRIPTEN_SYSTEM_PROCESSOR wasm32)
include(/usr/share/emscripten/cmake/Modules/Platform/Emscripten.cmake)
find_program(FACETEX_NODE NAMES node nodejs REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${FACETEX_NODE} --no-experimental-fetch CACHE STRING "" FORCE)
set(CMAKE_C_FLAGS_INIT "-fexceptions")
set(CMAKE_CXX_FLAGS_INIT "-fexceptions")
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "-fexceptions -sNODERAWFS=1 -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=4GB -sINITIAL_MEMORY=64MB -sTOTAL_STACK=16MB -sEXIT_RUNTIME=1 --pre-js ${CMAKE_CURRENT_LIST_DIR}/wasm32-env.js")
set(CMAKE_C_LINKER_LAUNCHER env NODE_PATH=/usr/share/nodejs)
set(CMAKE_CXX_LINKER_LAUNCHER env NODE_PATH=/usr/share/nodejs)
# The header-only dependencies through a folder of links (cross-include.cmake; never the host's /usr/include,
# whose glibc headers are not emscripten's musl).
include(${CMAKE_CURRENT_LIST_DIR}/cross-include.cmake)
