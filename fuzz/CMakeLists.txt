# libFuzzer targets (CLUMP2D_FUZZ=ON, clang++ only). The library is instrumented for coverage and
# AddressSanitizer too, so the fuzzer sees inside the readers.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CLUMP2D_FUZZ needs clang++ (-DCMAKE_CXX_COMPILER=clang++)")
endif()
foreach(layer ${CLUMP2D_LAYER_TARGETS})  # clump2d_lib is an interface over the layer libraries
  target_compile_options(${layer} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -g)
endforeach()
target_link_options(clump2d_lib INTERFACE -fsanitize=address,undefined)
add_executable(fuzz_scene_reader ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scene_reader.cpp)
target_compile_options(fuzz_scene_reader PRIVATE -fsanitize=fuzzer,address,undefined -g)
target_link_options(fuzz_scene_reader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_scene_reader PRIVATE clump2d_lib)
