# libFuzzer harnesses (clang, EYEINHAND_BUILD_FUZZERS=ON): one executable per reader; see
# scripts/fuzz.sh for running them. The JSON harness is compiled once per file kind, the kind fixed at
# compile time (EYEINHAND_FUZZ_KIND), so that each executable holds only its own reader's code: the
# code that scripts/fuzz_closure.py finds and scripts/fuzz_campaign.sh counts hours against.
foreach(pair IN ITEMS observations:kObservations camera:kCamera target:kTarget pose:kPose robot:kRobot
                      identify:kIdentify handeye_data:kHandEyeData handeye_result:kHandEyeResult
                      moveit_samples:kMoveit)
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 kind)
  list(GET pair 1 enumerator)
  add_executable(fuzz_json_${kind} json_reader_fuzzer.cc)
  target_compile_definitions(fuzz_json_${kind} PRIVATE EYEINHAND_FUZZ_KIND=${enumerator})
  target_link_libraries(fuzz_json_${kind} PRIVATE eyeinhand::eyeinhand)
  target_link_options(fuzz_json_${kind} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_image image_reader_fuzzer.cc)
target_link_libraries(fuzz_image PRIVATE eyeinhand::eyeinhand)
target_link_options(fuzz_image PRIVATE -fsanitize=fuzzer)
# The readers of other tools' text formats (camera files, URDF, pose streams, ViSP pose YAML), one
# executable per kind, the same way.
foreach(pair IN ITEMS camera_file:kCameraFile urdf:kUrdf pose_stream:kPoseStream visp_pose:kVispPose)
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 kind)
  list(GET pair 1 enumerator)
  add_executable(fuzz_text_${kind} text_reader_fuzzer.cc)
  target_compile_definitions(fuzz_text_${kind} PRIVATE EYEINHAND_FUZZ_KIND=${enumerator})
  target_link_libraries(fuzz_text_${kind} PRIVATE eyeinhand::eyeinhand)
  target_link_options(fuzz_text_${kind} PRIVATE -fsanitize=fuzzer)
endforeach()
