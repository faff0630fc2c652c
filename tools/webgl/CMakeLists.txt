# tools/webgl: the WebGL2 backend (SPEC.md §7.8). facetex-webgl-pack is its CPU half (scene set-up with the
# oracle's own code, and the PNG/PFM writer of the page's pixels); the page and the Chromium driver are
# JavaScript beside it (render, render-suite, ci-check). No GL or browser is needed to build it.
add_executable(facetex_webgl_pack webgl_pack.cpp)
set_target_properties(facetex_webgl_pack PROPERTIES OUTPUT_NAME facetex-webgl-pack RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(facetex_webgl_pack PRIVATE facetex_scene facetex facetex_flags)
target_include_directories(facetex_webgl_pack PRIVATE ${CMAKE_SOURCE_DIR}/src/raster)

# CTest: the backend in headless Chromium (label `webgl`): tools/webgl/ci-check on the exported suite (with the
# shared meshes when present) and the feature scenes, and the single-scene driver's errors. Skipped (77, with
# the reason in its output) when chromium or node is not installed — a failure when CI is set.
if(FACETEX_BUILD_TESTS)
  enable_testing()
  add_test(NAME webgl_chromium COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test-webgl ${CMAKE_BINARY_DIR} "${FACETEX_SHARED_DATA}")
  set_tests_properties(webgl_chromium PROPERTIES LABELS webgl TIMEOUT 900 SKIP_RETURN_CODE 77
                       REQUIRED_FILES "${CMAKE_BINARY_DIR}/facetex;${CMAKE_BINARY_DIR}/facetex-webgl-pack")
endif()
