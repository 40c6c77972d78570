#include "qp/core/catalogue/catalogue.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "qp/core/topology/build_topology.h"

namespace {

nlohmann::json load(const char* path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

const nlohmann::json& project_catalogue() {
  static const nlohmann::json j = load(QP_PROJECT_CATALOGUE);
  return j;
}

const nlohmann::json& entry(const qp::Pattern& p) {
  for (const auto& e : project_catalogue().at("patterns")) {
    if (e.at("key") == p.key()) return e;
  }
  throw std::runtime_error("pattern missing from the catalogue file: " + p.key());
}

TEST(PatternCatalogue, project_copy_equals_shared_catalogue) {
  if (!std::filesystem::exists(QP_SHARED_CATALOGUE)) GTEST_SKIP() << "../shared not present";
  EXPECT_EQ(load(QP_SHARED_CATALOGUE), project_catalogue());
}

TEST(PatternCatalogue, holds_all_twenty_patterns) {
  EXPECT_EQ(qp::patterns().size(), 20u);
  EXPECT_EQ(project_catalogue().at("patterns").size(), qp::patterns().size());
  const std::map<int, size_t> per_n = {{2, 2}, {3, 4}, {4, 5}, {5, 5}, {6, 4}};
  for (auto [n, count] : per_n) EXPECT_EQ(qp::patterns_for(n).size(), count) << "N=" << n;
}

TEST(PatternCatalogue, derived_columns_match_listed_columns) {
  for (const auto& p : qp::patterns()) {
    const auto& e = entry(p);
    EXPECT_EQ(p.columns, e.at("constraint_matrix_columns").get<std::vector<std::vector<int>>>())
        << p.key();
    EXPECT_EQ(p.constant, e.at("constant").get<std::vector<int>>()) << p.key();
    EXPECT_EQ(p.constant, e.at("base_side_counts").get<std::vector<int>>()) << p.key();
    EXPECT_EQ(p.data.parameters, e.at("parameters").get<std::vector<std::string>>()) << p.key();
  }
}

TEST(PatternCatalogue, derived_sides_and_polychords_match_listed_ones) {
  for (const auto& p : qp::patterns()) {
    const auto& e = entry(p);
    std::vector<std::vector<std::string>> sides;
    for (const auto& s : p.side_labels) {
      std::vector<std::string> names;
      for (int v : s) names.push_back(p.data.labels[v]);
      sides.push_back(names);
    }
    EXPECT_EQ(sides, e.at("sides").get<std::vector<std::vector<std::string>>>()) << p.key();
    for (const auto& pc : e.at("polychords")) {
      const int j = p.parameter_index(pc.at("parameter").get<std::string>());
      ASSERT_GE(j, 0) << p.key();
      EXPECT_EQ(p.end_sides[j][0], pc.at("end_sides")[0].get<int>())
          << p.key() << " " << pc.at("parameter");
      EXPECT_EQ(p.end_sides[j][1], pc.at("end_sides")[1].get<int>())
          << p.key() << " " << pc.at("parameter");
      int rungs_on_strip = 0;
      for (size_t ed = 0; ed < p.edges.size(); ++ed) rungs_on_strip += p.edge_param[ed] == j;
      EXPECT_EQ(rungs_on_strip, static_cast<int>(pc.at("rungs").size()))
          << p.key() << " " << pc.at("parameter");
    }
  }
}

TEST(PatternCatalogue, q_columns_equal_p_columns) {
  for (const auto& p : qp::patterns()) {
    for (int j = 0; j < p.num_params; ++j) {
      const auto& name = p.data.parameters[j];
      if (name[0] != 'q') continue;
      const int pj = p.parameter_index("p" + name.substr(1));
      ASSERT_GE(pj, 0) << p.key() << " " << name;
      EXPECT_EQ(p.columns[j], p.columns[pj]) << p.key() << " " << name;
    }
  }
}

TEST(PatternCatalogue, base_mesh_irregular_vertices_match_listed_valences) {
  for (const auto& p : qp::patterns()) {
    const auto& listed = entry(p).at("irregular_vertices_zero_params");
    const std::vector<long long> zeros(p.num_params, 0);
    const auto topo = qp::build_topology(p, zeros, 0);
    EXPECT_EQ(static_cast<int>(topo.singularities.size()), listed.at("count").get<int>())
        << p.key();
    EXPECT_EQ(p.irregular_count(), listed.at("count").get<int>()) << p.key();
    std::map<std::string, int> got;
    for (const auto& s : topo.singularities)
      got[p.data.labels.at(s.vertex)] = s.valence;  // base ids = labels
    const auto want = listed.at("valences").get<std::map<std::string, int>>();
    EXPECT_EQ(got, want) << p.key();
  }
}

TEST(PatternCatalogue, default_order_matches_the_catalogue) {
  for (const auto& [n, ids] : project_catalogue().at("default_selection_order").items()) {
    EXPECT_EQ(qp::default_selection_order(std::stoi(n)), ids.get<std::vector<int>>()) << "N=" << n;
  }
}

}  // namespace
