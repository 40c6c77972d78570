add_executable(quadpatch main.cpp)
target_link_libraries(quadpatch PRIVATE qp::api qp_flags)
