# libFuzzer harnesses (clang, EYEINHAND_BUILD_FUZZERS=ON): one executable per reader; see
# scripts/fuzz.sh for running them. The JSON harness is compiled once and linked once per file kind
# (the executable's name selects the reader).
add_library(fuzz_json_reader OBJECT json_reader_fuzzer.cc)
target_link_libraries(fuzz_json_reader PRIVATE eyeinhand::eyeinhand)
foreach(kind IN ITEMS observations camera target pose robot identify handeye_data handeye_result moveit_samples)
  add_executable(fuzz_json_${kind} $<TARGET_OBJECTS:fuzz_json_reader>)
  target_link_libraries(fuzz_json_${kind} PRIVATE eyeinhand::eyeinhand)
  target_link_options(fuzz_json_${kind} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_image image_reader_fuzzer.cc)
target_link_libraries(fuzz_image PRIVATE eyeinhand::eyeinhand)
target_link_options(fuzz_image PRIVATE -fsanitize=fuzzer)
