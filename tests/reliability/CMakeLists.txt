include(GoogleTest)
add_executable(qp_reliability_tests
  corpus_replay_test.cpp
  concurrency_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/fuzz/endpoints.cpp)
target_link_libraries(qp_reliability_tests PRIVATE qp::api nlohmann_json::nlohmann_json Threads::Threads
  GTest::gtest_main qp_flags)
target_compile_definitions(qp_reliability_tests PRIVATE QP_FUZZ_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz")
gtest_discover_tests(qp_reliability_tests DISCOVERY_TIMEOUT 60)
