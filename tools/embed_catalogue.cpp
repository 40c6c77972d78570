// Build-time tool: turns core/data/catalogue.json into C++ source for qp::catalogue_data(),
// so the product carries the catalogue without reading files or parsing JSON at run time.
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

std::string int_list(const nlohmann::json& a) {
  std::ostringstream out;
  out << "{";
  for (size_t i = 0; i < a.size(); ++i) out << (i ? ", " : "") << a[i].get<int>();
  out << "}";
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: embed_catalogue catalogue.json out.cpp\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  nlohmann::json cat = nlohmann::json::parse(in);
  std::ostringstream out;
  out << "// Generated from core/data/catalogue.json by tools/embed_catalogue.cpp. Do not edit.\n"
         "#include \"qp/core/catalogue/catalogue.h\"\n\nnamespace qp {\n\n"
         "const std::vector<PatternData>& catalogue_data() {\n"
         "  using R = LinearConstraint::Relation;\n"
         "  static const std::vector<PatternData> data = {\n";
  for (const auto& p : cat.at("patterns")) {
    std::map<std::string, int> index;
    std::vector<std::string> labels;
    for (const auto& c : p.at("corners")) labels.push_back(c);
    for (const auto& v : p.at("other_vertices")) labels.push_back(v);
    for (size_t i = 0; i < labels.size(); ++i) index[labels[i]] = static_cast<int>(i);
    out << "    {" << quoted(p.at("key")) << ", " << p.at("num_sides").get<int>() << ", "
        << p.at("id").get<int>() << ", "
        << (p.at("default_order").is_null() ? -1 : p.at("default_order").get<int>()) << ",\n";
    out << "     {";
    for (size_t i = 0; i < labels.size(); ++i) out << (i ? ", " : "") << quoted(labels[i]);
    out << "},\n     {";
    bool first = true;
    for (const auto& f : p.at("faces")) {
      out << (first ? "" : ", ") << "{" << index.at(f[0]) << ", " << index.at(f[1]) << ", "
          << index.at(f[2]) << ", " << index.at(f[3]) << "}";
      first = false;
    }
    out << "},\n     {";
    const auto& params = p.at("parameters");
    for (size_t i = 0; i < params.size(); ++i) out << (i ? ", " : "") << quoted(params[i]);
    out << "},\n     {";
    for (size_t i = 0; i < params.size(); ++i) {
      std::string seed = "{-1, -1}";
      for (const auto& pc : p.at("polychords")) {
        if (pc.at("parameter") == params[i]) {
          seed = "{" + std::to_string(index.at(pc.at("seed_edge")[0])) + ", " +
                 std::to_string(index.at(pc.at("seed_edge")[1])) + "}";
        }
      }
      out << (i ? ", " : "") << seed;
    }
    out << "},\n";
    const auto& r = p.at("default_recipe");
    out << "     {";
    if (r.at("centering").is_null()) {
      out << "-1, 1";
    } else {
      out << r.at("centering").at("index").get<int>() << ", "
          << r.at("centering").at("half_width").get<int>();
    }
    out << ", {";
    first = true;
    for (const auto& c : r.at("extra_constraints")) {
      std::string rel = c.at("relation");
      std::string relation = rel == "<="   ? "R::kLessEqual"
                             : rel == ">=" ? "R::kGreaterEqual"
                                           : "R::kEqual";
      out << (first ? "" : ", ") << "{" << int_list(c.at("coeffs")) << ", " << relation << ", "
          << c.at("rhs").get<int>() << "}";
      first = false;
    }
    out << "}, " << int_list(r.at("objective").at("coeffs")) << ", "
        << (r.at("objective").at("sense") == "maximize" ? "true" : "false") << "},\n";
    out << "     " << p.at("irregular_vertices_zero_params").at("count").get<int>() << "},\n";
  }
  out << "  };\n  return data;\n}\n\n}  // namespace qp\n";
  std::ofstream(argv[2]) << out.str();
  return 0;
}
