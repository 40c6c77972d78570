# Google Benchmark programs (only configured when the package is found, see the top
# CMakeLists.txt). Labelled Benchmark so `ctest -LE Benchmark` skips them.
add_executable(qp_bench_core bench_core.cpp)
target_link_libraries(qp_bench_core PRIVATE qp::core benchmark::benchmark qp_flags)
target_include_directories(qp_bench_core PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)  # solve_patch.h
target_compile_definitions(qp_bench_core PRIVATE QP_BENCH_INPUTS="${CMAKE_CURRENT_SOURCE_DIR}/bench_inputs.txt")
# The quality table (a plain program: it counts, it does not time stages).
add_executable(qp_quality_bench quality_bench.cpp)
target_link_libraries(qp_quality_bench PRIVATE qp::core qp_flags)
target_include_directories(qp_quality_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)  # boundary_shapes.h, solve_patch.h
target_compile_definitions(qp_quality_bench PRIVATE QP_BENCH_INPUTS="${CMAKE_CURRENT_SOURCE_DIR}/bench_inputs.txt")
add_executable(qp_decompose_bench decompose_bench.cpp)
target_link_libraries(qp_decompose_bench PRIVATE qp::core benchmark::benchmark qp_flags)

if(QP_BUILD_TESTS)
  # A short smoke run so a broken benchmark is noticed; excluded from the default test run.
  add_test(NAME bench_core_smoke COMMAND qp_bench_core --benchmark_min_time=0.01 --benchmark_filter=8,6,4,10)
  set_tests_properties(bench_core_smoke PROPERTIES LABELS Benchmark)
endif()

# bench_inputs.txt is a copy of the shared input lists; say so when the two drift apart.
set(QP_SHARED_BENCH_INPUTS ${PROJECT_SOURCE_DIR}/../shared/bench/bench_inputs.txt)
if(EXISTS ${QP_SHARED_BENCH_INPUTS})
  file(READ ${QP_SHARED_BENCH_INPUTS} qp_shared_inputs)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/bench_inputs.txt qp_local_inputs)
  if(NOT qp_shared_inputs STREQUAL qp_local_inputs)
    message(WARNING "bench/bench_inputs.txt differs from ${QP_SHARED_BENCH_INPUTS}")
  endif()
endif()
# Layout histograms and timing above six sides (a plain program: it prints tables).
add_executable(qp_layout_bench layout_bench.cpp)
target_link_libraries(qp_layout_bench PRIVATE qp::core qp_flags)
target_include_directories(qp_layout_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)  # solve_patch.h
target_compile_definitions(qp_layout_bench PRIVATE QP_BENCH_INPUTS="${CMAKE_CURRENT_SOURCE_DIR}/bench_inputs.txt")
# The corner search of 64-point loops (qp::solve with a loop).
add_executable(qp_corners_bench corners_bench.cpp)
target_link_libraries(qp_corners_bench PRIVATE qp::core benchmark::benchmark qp_flags)
target_include_directories(qp_corners_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)  # loop_shapes.h

# Patch networks: counts, all-in route, GLPK, Catmull-Clark valences, regularity (a plain
# program; cage files from bench/network_cages.py on its command line).
add_executable(qp_network_bench network_bench.cpp)
target_link_libraries(qp_network_bench PRIVATE qp::api qp_flags)
target_include_directories(qp_network_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)  # network_cages.h
