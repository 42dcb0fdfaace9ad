# libFuzzer target for the scene parser (clang only): cmake -DKCONTACT_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
add_executable(scene_fuzz scene_fuzz.cpp)
target_compile_options(scene_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(scene_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(scene_fuzz PRIVATE kcontact::app)
