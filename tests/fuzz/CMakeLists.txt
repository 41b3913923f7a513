# libFuzzer harnesses, one per reader, and the program that writes their seed
# corpora with our own writers (scripts/fuzz.sh, docs/reliability.md). Built
# only with -DFBD_FUZZ=ON under clang.
set(FBD_FUZZ_HARNESSES media audio_file lvx point_cloud manifest overrides rig config truth
    h5_store model_file)
foreach(name ${FBD_FUZZ_HARNESSES})
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_compile_options(fuzz_${name} PRIVATE -Wall -Wextra)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE fbd::io)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
# Readers that live above io, compiled in alone: their modules would bring the
# vision stack and LibTorch, and these files need only io and core.
target_sources(fuzz_overrides PRIVATE ${PROJECT_SOURCE_DIR}/lib/fbd/dataset/label_overrides.cc)
find_package(toml11 REQUIRED)
target_sources(fuzz_config PRIVATE ${PROJECT_SOURCE_DIR}/lib/fbd/eval/experiment.cc
                                   ${PROJECT_SOURCE_DIR}/lib/fbd/dataset/chain_settings.cc
                                   ${PROJECT_SOURCE_DIR}/lib/fbd/vision/scene_anchor.cc)
target_link_libraries(fuzz_config PRIVATE fbd::tool toml11::toml11 opencv_imgproc)

add_executable(fuzz_seeds fuzz_seeds.cc)
target_compile_options(fuzz_seeds PRIVATE -Wall -Wextra)
target_link_libraries(fuzz_seeds PRIVATE fbd::io)
set_target_properties(fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
