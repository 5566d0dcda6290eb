include(GoogleTest)

# aida_add_test(<name> SOURCES <files...> LIBS <targets...> [LABELS <labels...>] [SERIAL])
# One GoogleTest executable per component test; every TEST becomes a CTest case with the labels given
# ("unit" by default; integration tests say "integration" so `ctest -LE integration` stays fast).
function(aida_add_test name)
  # SERIAL: the tests compare wall times, so ctest runs them alone (nothing else in parallel).
  cmake_parse_arguments(arg "SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  set(serial FALSE)
  if(arg_SERIAL)
    set(serial TRUE)
  endif()
  if(NOT arg_LABELS)
    set(arg_LABELS unit)
  endif()
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_LIBS} aida::test_util GTest::gtest GTest::gtest_main
                                        aida::compile_options)
  gtest_discover_tests(${name}
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    # TIMEOUT: a hang (one was seen once inside libsumo's setSpeed in a DDS test's child run) fails that
    # test after 10 minutes instead of holding CI to its limit; the longest test takes about 70 s.
    PROPERTIES LABELS "${arg_LABELS}" RUN_SERIAL ${serial} TIMEOUT 600
               ENVIRONMENT "AIDA_SOURCE_DIR=${PROJECT_SOURCE_DIR};AIDA_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared"
    DISCOVERY_TIMEOUT 60)
endfunction()
