# Google Benchmark programs (not part of the default test run).
add_executable(qp_decompose_bench decompose_bench.cpp)
target_link_libraries(qp_decompose_bench PRIVATE qp::core benchmark::benchmark qp_flags)
