# Build-time tool that embeds the catalogue as C++ data.
add_executable(qp_embed_catalogue ${PROJECT_SOURCE_DIR}/tools/embed_catalogue.cpp)
target_link_libraries(qp_embed_catalogue PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(qp_embed_catalogue PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)

set(QP_CATALOGUE_JSON ${CMAKE_CURRENT_SOURCE_DIR}/data/catalogue.json)
set(QP_CATALOGUE_CPP ${CMAKE_CURRENT_BINARY_DIR}/catalogue_data.cpp)
add_custom_command(
  OUTPUT ${QP_CATALOGUE_CPP}
  COMMAND qp_embed_catalogue ${QP_CATALOGUE_JSON} ${QP_CATALOGUE_CPP}
  DEPENDS qp_embed_catalogue ${QP_CATALOGUE_JSON}
  COMMENT "Embedding the pattern catalogue")

add_library(qp_core
  src/catalogue/catalogue.cpp
  src/select/ilp.cpp
  src/select/exact_ilp.cpp
  src/select/select_pattern.cpp
  src/select/selection_cache.cpp
  src/topology/build_topology.cpp
  src/geometry/place_vertices.cpp
  src/geometry/untangle.cpp
  src/geometry/envelope_cholesky.cpp
  src/geometry/frontal_cholesky.cpp
  src/fill/fill_patch.cpp
  src/explore/explore.cpp
  src/decompose/decompose.cpp
  src/decompose/chain_search.cpp
  src/topology/layout.cpp
  src/topology/resolve_layout.cpp
  src/decompose/chord_search.cpp
  src/quality/rank.cpp
  src/choose/choose_layout.cpp
  src/explore/layout_explore.cpp
  src/quality/quality.cpp
  src/geometry/continue_surface.cpp
  src/geometry/odd_loops.cpp
  src/corners/corners.cpp
  src/solve/solve.cpp
  src/network/counts.cpp
  src/network/regularity.cpp
  src/network/tjoin.cpp
  src/network/network.cpp
  src/network/cage_io.cpp
  ${QP_CATALOGUE_CPP})
add_library(qp::core ALIAS qp_core)
target_include_directories(qp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(qp_core PRIVATE Eigen3::Eigen OpenMeshCore GLPK::GLPK qp_flags)
# LEMON (header templates plus a small static library): the network counts' matching.
target_include_directories(qp_core SYSTEM PRIVATE ${LEMON_INCLUDE_DIRS})
target_link_libraries(qp_core PRIVATE ${LEMON_LIBRARIES})
# LEMON 1.3's maps call std::allocator::construct, removed in C++20: its one seam is C++17.
set_source_files_properties(src/network/tjoin.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
target_compile_definitions(qp_core PRIVATE _USE_MATH_DEFINES)
