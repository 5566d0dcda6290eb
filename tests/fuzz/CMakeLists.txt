# libFuzzer targets, one per reader of user files (AIDA_FUZZ=ON, clang, with AIDA_SANITIZE for ASan +
# UBSan). Each is a CTest case labelled "fuzz": a bounded pass of AIDA_FUZZ_SECONDS from the committed seed
# corpus corpus/<target>/ (new inputs go to the build tree, never into the source tree), with the
# invariant's limits: 10 s per input and 1 GB (the inputs libFuzzer makes are at most as long as the
# largest seed, 4 KB at least). A crash writes its input to <build>/tests/fuzz/artifacts/ and fails the test; it
# then becomes a regression test of the reader it broke.
set(AIDA_FUZZ_SECONDS 20 CACHE STRING "Seconds of fuzzing per target in the CTest pass")

function(aida_add_fuzz_target name)
  cmake_parse_arguments(arg "" "" "LIBS" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_include_directories(${name}_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name}_fuzz PRIVATE ${arg_LIBS} aida::compile_options)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
                   UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
                   sh -c "mkdir -p '${work}' '${CMAKE_CURRENT_BINARY_DIR}/artifacts' && exec \"$0\" \"$@\""
                   $<TARGET_FILE:${name}_fuzz> -max_total_time=${AIDA_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=1024
                   -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}-
                   ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

aida_add_fuzz_target(track_csv LIBS aida::interaction)
aida_add_fuzz_target(lanelet_map LIBS aida::preprocess)
aida_add_fuzz_target(scenario_config LIBS aida::preprocess)
aida_add_fuzz_target(dataset LIBS aida::preprocess)
aida_add_fuzz_target(ngsim LIBS aida::interaction)
aida_add_fuzz_target(highd LIBS aida::interaction)
aida_add_fuzz_target(model_file LIBS aida::model_io)
aida_add_fuzz_target(monitor_recording LIBS aida_monitor_core)
