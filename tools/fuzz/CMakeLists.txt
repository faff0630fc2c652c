# libFuzzer targets (FACETEX_FUZZ=ON, clang only). The sources under test are compiled into each fuzzer with
# coverage instrumentation and ASan/UBSan; the seed corpora live next to this file (corpus_obj/, corpus_json/).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FACETEX_FUZZ=ON needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
add_executable(fuzz_obj fuzz_obj.cpp
  ${CMAKE_SOURCE_DIR}/src/obj/obj.cpp ${CMAKE_SOURCE_DIR}/src/obj/obj_ref.cpp ${CMAKE_SOURCE_DIR}/src/obj/obj_scan.cpp
  ${CMAKE_SOURCE_DIR}/src/obj/obj_scan_avx2.cpp
  ${CMAKE_SOURCE_DIR}/src/obj/obj_lex.cpp ${CMAKE_SOURCE_DIR}/src/obj/obj_float.cpp ${CMAKE_SOURCE_DIR}/src/obj/obj_chunk.cpp
  ${CMAKE_SOURCE_DIR}/src/obj/obj_source.cpp ${CMAKE_SOURCE_DIR}/src/obj/obj_assemble.cpp
  ${CMAKE_SOURCE_DIR}/src/obj/obj_triangulate.cpp ${CMAKE_SOURCE_DIR}/src/obj/mtl.cpp
  ${CMAKE_SOURCE_DIR}/src/obj/obj_write.cpp ${CMAKE_SOURCE_DIR}/src/base/path.cpp ${CMAKE_SOURCE_DIR}/src/base/io.cpp
  ${CMAKE_SOURCE_DIR}/src/base/json.cpp ${CMAKE_SOURCE_DIR}/src/base/parallel.cpp ${CMAKE_SOURCE_DIR}/src/base/common.cpp)
target_include_directories(fuzz_obj PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src/obj)
target_include_directories(fuzz_obj SYSTEM PRIVATE ${FACETEX_GLM_INCLUDE})
target_compile_definitions(fuzz_obj PRIVATE FACETEX_VERSION="${PROJECT_VERSION}")
target_compile_options(fuzz_obj PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
  -fno-omit-frame-pointer -gline-tables-only -ffp-contract=off)
target_link_options(fuzz_obj PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_obj PRIVATE Threads::Threads)
set_target_properties(fuzz_obj PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The JSON reader and the readers built on it: camera files, pin files (with resolve_pins and the landmark fit)
# and landmark maps; seed corpus corpus_json/. Every source it needs is listed (the library is not linked: its
# other stages would need the sanitizer flags too).
add_executable(fuzz_json fuzz_json.cpp
  ${CMAKE_SOURCE_DIR}/src/base/json.cpp ${CMAKE_SOURCE_DIR}/src/base/common.cpp ${CMAKE_SOURCE_DIR}/src/base/io.cpp
  ${CMAKE_SOURCE_DIR}/src/base/path.cpp ${CMAKE_SOURCE_DIR}/src/base/detmath.cpp
  ${CMAKE_SOURCE_DIR}/src/camera/camera.cpp ${CMAKE_SOURCE_DIR}/src/camera/pinhole.cpp
  ${CMAKE_SOURCE_DIR}/src/camera/linalg.cpp ${CMAKE_SOURCE_DIR}/src/camera/landmark_fit.cpp
  ${CMAKE_SOURCE_DIR}/src/camera/mesh_landmarks.cpp ${CMAKE_SOURCE_DIR}/src/camera/pins.cpp
  ${CMAKE_SOURCE_DIR}/src/cli/scene/scene_file.cpp)
target_include_directories(fuzz_json PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src/camera
  ${CMAKE_SOURCE_DIR}/src/cli ${CMAKE_SOURCE_DIR}/src/cli/scene)
target_include_directories(fuzz_json SYSTEM PRIVATE ${FACETEX_GLM_INCLUDE})
target_compile_definitions(fuzz_json PRIVATE FACETEX_VERSION="${PROJECT_VERSION}")
target_compile_options(fuzz_json PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
  -fno-omit-frame-pointer -gline-tables-only -ffp-contract=off)
target_link_options(fuzz_json PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_json PRIVATE Threads::Threads)
set_target_properties(fuzz_json PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
