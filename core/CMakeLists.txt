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
  src/catalogue.cpp
  src/ilp.cpp
  src/exact_ilp.cpp
  src/select_pattern.cpp
  src/selection_cache.cpp
  src/build_topology.cpp
  src/place_vertices.cpp
  src/untangle.cpp
  src/frontal_cholesky.cpp
  src/quadrangulate.cpp
  src/explore.cpp
  src/decompose.cpp
  src/layout.cpp
  src/chord_search.cpp
  src/rank.cpp
  src/choose_layout.cpp
  src/layout_explore.cpp
  src/quality.cpp
  src/continue_surface.cpp
  src/odd_loops.cpp
  ${QP_CATALOGUE_CPP})
add_library(qp::core ALIAS qp_core)
target_include_directories(qp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(qp_core PRIVATE Eigen3::Eigen OpenMeshCore GLPK::GLPK qp_flags)
target_compile_definitions(qp_core PRIVATE _USE_MATH_DEFINES)
