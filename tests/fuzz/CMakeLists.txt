# libFuzzer targets, one per endpoint, built only with -DQP_FUZZ=ON (clang). tests/fuzz/run.sh
# runs each for a bounded time on its corpus/ folder.
add_library(qp_fuzz_support STATIC endpoints.cpp)
target_link_libraries(qp_fuzz_support PUBLIC qp::api PRIVATE qp_flags)

foreach(endpoint quadrangulate alternatives adjust transfer batch)
  add_executable(fuzz_${endpoint} handlers_fuzz.cpp)
  target_compile_definitions(fuzz_${endpoint} PRIVATE QP_FUZZ_ENDPOINT="${endpoint}")
  target_link_libraries(fuzz_${endpoint} PRIVATE qp_fuzz_support qp_flags)
  target_link_options(fuzz_${endpoint} PRIVATE -fsanitize=fuzzer)
endforeach()

# The request layer: method, path, query and Content-Type through the API router.
add_executable(fuzz_request request_fuzz.cpp)
target_link_libraries(fuzz_request PRIVATE qp_fuzz_support qp_flags)
target_link_options(fuzz_request PRIVATE -fsanitize=fuzzer)
