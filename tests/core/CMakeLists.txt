add_executable(qp_core_tests
  catalogue_test.cpp
  pattern_test.cpp
  sweep_test.cpp
  explore_test.cpp
  concurrency_test.cpp
  selection_cache_test.cpp
  selection_precheck_test.cpp
  selection_golden_test.cpp
  ilp_test.cpp
  positions_test.cpp
  frontal_cholesky_test.cpp
  decompose_test.cpp
  layout_test.cpp
  prefer_test.cpp
  quality_test.cpp
  odd_loops_test.cpp
  continue_surface_test.cpp
  corners_test.cpp
  side_singularities_test.cpp
  network_test.cpp
  network_regularity_test.cpp
  classic_matching.cpp)
target_link_libraries(qp_core_tests PRIVATE qp::core nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads qp_flags)
# network_test.cpp checks the counts against the classic T-join reduction, also in LEMON.
target_include_directories(qp_core_tests SYSTEM PRIVATE ${LEMON_INCLUDE_DIRS})
target_link_libraries(qp_core_tests PRIVATE ${LEMON_LIBRARIES})
set_source_files_properties(classic_matching.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
target_compile_definitions(qp_core_tests PRIVATE
  QP_PROJECT_CATALOGUE="${PROJECT_SOURCE_DIR}/core/data/catalogue.json"
  QP_SHARED_CATALOGUE="${PROJECT_SOURCE_DIR}/../shared/patterns/catalogue.json"
  QP_SELECTION_GOLDEN="${CMAKE_CURRENT_SOURCE_DIR}/data/selection_golden.txt")
# frontal_cholesky_test.cpp tests an internal header of the core library.
target_include_directories(qp_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
gtest_discover_tests(qp_core_tests DISCOVERY_TIMEOUT 60)
target_include_directories(qp_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)  # side_box.h

# Writes tests/core/data/selection_golden.txt (the answers selection_golden_test compares with).
add_executable(qp_selection_golden selection_golden_tool.cpp)
target_link_libraries(qp_selection_golden PRIVATE qp::core qp_flags)
target_include_directories(qp_selection_golden PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)
