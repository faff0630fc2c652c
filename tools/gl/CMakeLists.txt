# tools/gl: the GL variant (facetex-gl), the oracle harness (facetex-oracle) and the GL peer of
# `facetex bench raster --vs-gl`. Optional: built only when EGL and OpenGL are found (tools/CMakeLists.txt);
# the library never links GL. GL_GLEXT_PROTOTYPES binds the GL 4.5 entry points through libOpenGL or libGL.
add_library(facetex_gl STATIC gl_renderer.cpp)
target_link_libraries(facetex_gl PUBLIC facetex ${FACETEX_GL_LIBRARY} OpenGL::EGL PRIVATE facetex_flags)
target_include_directories(facetex_gl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_SOURCE_DIR}/src/raster)

add_executable(facetex_gl_cli gl_main.cpp)
set_target_properties(facetex_gl_cli PROPERTIES OUTPUT_NAME facetex-gl RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(facetex_gl_cli PRIVATE facetex_gl facetex_scene facetex_flags)
# The scene words (src/cli/scene_words.hpp, header-only) are the CLI's; facetex-gl takes the same options.
target_include_directories(facetex_gl_cli PRIVATE ${CMAKE_SOURCE_DIR}/src/cli)

add_executable(facetex_oracle oracle_main.cpp)
set_target_properties(facetex_oracle PROPERTIES OUTPUT_NAME facetex-oracle RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(facetex_oracle PRIVATE facetex_scene facetex facetex_flags)

# CTest: the whole suite on Mesa llvmpipe (software, surfaceless EGL), label `oracle`. The table is written to
# the build folder and compared with reference/gl-llvmpipe.tsv under --require-match: another llvmpipe or Mesa
# version ("not compared"), a row missing on either side, or no EGL display / GL 4.5 context fails the test
# instead of passing without a comparison (regenerate the reference as reference/CHANGES.md says).
if(FACETEX_BUILD_TESTS)
  enable_testing()
  add_test(NAME oracle_llvmpipe
           COMMAND facetex_oracle --facetex $<TARGET_FILE:facetex_cli> --gl $<TARGET_FILE:facetex_gl_cli>
                   --data ${FACETEX_SHARED_DATA} --table ${CMAKE_BINARY_DIR}/gl-llvmpipe.tsv
                   --expect ${CMAKE_SOURCE_DIR}/reference/gl-llvmpipe.tsv --require-match)
  set_tests_properties(oracle_llvmpipe PROPERTIES LABELS oracle TIMEOUT 600
                       ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1;GALLIUM_DRIVER=llvmpipe;EGL_PLATFORM=surfaceless")
endif()
