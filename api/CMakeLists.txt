add_library(qp_api src/errors.cpp src/formats.cpp src/handlers.cpp src/network_handler.cpp src/request_params.cpp
  src/worker_pool.cpp
  src/openapi.cpp src/router.cpp)
add_library(qp::api ALIAS qp_api)
find_package(fmt REQUIRED)  # Dragonbox: the shortest digits of a JSON number
target_include_directories(qp_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(qp_api PUBLIC qp::core nlohmann_json::nlohmann_json PRIVATE fmt::fmt Threads::Threads qp_flags)
