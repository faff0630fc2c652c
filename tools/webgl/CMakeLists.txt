# tools/webgl: the WebGL2 backend (SPEC.md §7.8). facetex-webgl-pack is its CPU half (scene set-up with the
# oracle's own code, and the PNG/PFM writer of the page's pixels); the page and the Chromium driver are
# JavaScript beside it (render, render-suite, ci-check). No GL or browser is needed to build it.
add_executable(facetex_webgl_pack webgl_pack.cpp)
set_target_properties(facetex_webgl_pack PROPERTIES OUTPUT_NAME facetex-webgl-pack RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(facetex_webgl_pack PRIVATE facetex_scene facetex facetex_flags)
target_include_directories(facetex_webgl_pack PRIVATE ${CMAKE_SOURCE_DIR}/src/raster)
