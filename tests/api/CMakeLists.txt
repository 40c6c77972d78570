add_executable(qp_api_tests handlers_test.cpp router_test.cpp render_test.cpp layout_test.cpp network_test.cpp
  odd_ring_test.cpp geometry_test.cpp loop_test.cpp)
target_link_libraries(qp_api_tests PRIVATE qp::api nlohmann_json::nlohmann_json GTest::gtest_main qp_flags)
gtest_discover_tests(qp_api_tests DISCOVERY_TIMEOUT 60)
target_include_directories(qp_api_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)  # side_box.h
