find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(ZLIB REQUIRED)  # to inflate the gzip answers the tests receive
add_executable(qp_server_tests admission_test.cpp compression_test.cpp config_test.cpp
  static_files_test.cpp metrics_test.cpp server_test.cpp)
target_link_libraries(qp_server_tests PRIVATE qp_server PkgConfig::HTTPLIB_TEST spdlog::spdlog
  nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gtest_main Threads::Threads qp_flags)
gtest_discover_tests(qp_server_tests DISCOVERY_TIMEOUT 60)
