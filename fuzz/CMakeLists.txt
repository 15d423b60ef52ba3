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
# The readers of other tools' text formats (camera files, URDF, pose streams, ViSP pose YAML), one
# executable per kind, the same way.
add_library(fuzz_text_reader OBJECT text_reader_fuzzer.cc)
target_link_libraries(fuzz_text_reader PRIVATE eyeinhand::eyeinhand)
foreach(kind IN ITEMS camera_file urdf pose_stream visp_pose)
  add_executable(fuzz_text_${kind} $<TARGET_OBJECTS:fuzz_text_reader>)
  target_link_libraries(fuzz_text_${kind} PRIVATE eyeinhand::eyeinhand)
  target_link_options(fuzz_text_${kind} PRIVATE -fsanitize=fuzzer)
endforeach()
