# The HTTP server: qp_server (everything but main, for tests/server) and quadpatch-server.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# zlib (gzip answers, compression.cpp) is the server's alone: api and core never see it.
find_package(ZLIB REQUIRED)

add_library(qp_server STATIC src/admission.cpp src/compression.cpp src/config.cpp
  src/http_server.cpp src/metrics.cpp src/static_files.cpp)
target_include_directories(qp_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(qp_server PUBLIC qp::api PRIVATE PkgConfig::HTTPLIB spdlog::spdlog
  ZLIB::ZLIB Threads::Threads qp_flags)
# The web editor lives in the source tree's web/; --static-dir overrides it.
target_compile_definitions(qp_server PRIVATE QP_WEB_DIR="${PROJECT_SOURCE_DIR}/web")

add_executable(quadpatch-server src/main.cpp)
target_link_libraries(quadpatch-server PRIVATE qp_server spdlog::spdlog Threads::Threads qp_flags)
