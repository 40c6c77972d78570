#include "qp/api/formats.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <span>

#include "qp/core/catalogue/catalogue.h"

namespace qp::api {

std::string dump(const nlohmann::ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

nlohmann::ordered_json choice_json(int num_sides, const PatternChoice& choice) {
  const Pattern* p = find_pattern(num_sides, choice.id);
  nlohmann::ordered_json vars = nlohmann::ordered_json::object();
  for (int j = 0; j < p->num_params; ++j) vars[p->data.parameters[j]] = choice.variables[j];
  return {{"id", choice.id},
          {"key", p->key()},
          {"permutation", choice.permutation},
          {"variables", vars},
          {"irregular_vertices", p->irregular_count()}};
}

nlohmann::ordered_json decomposition_pattern_json(int irregular_count,
                                                  const nlohmann::ordered_json& layout) {
  return {{"id", nullptr},
          {"key", "decomposition"},
          {"permutation", nullptr},
          {"variables", nlohmann::ordered_json::object()},
          {"irregular_vertices", irregular_count},
          {"layout", layout}};
}

namespace {

nlohmann::ordered_json end_json(const ChordEnd& e) {
  if (e.kind == ChordEnd::Kind::kBoundary) return {{"boundary", e.vertex}};
  return {{"chord", e.chord}, {"at", e.at}, {"side", e.left ? "left" : "right"}};
}

nlohmann::ordered_json choice_fields(int num_sides, const PatternChoice& choice) {
  const Pattern* p = find_pattern(num_sides, choice.id);
  nlohmann::ordered_json vars = nlohmann::ordered_json::object();
  for (int j = 0; j < p->num_params; ++j) vars[p->data.parameters[j]] = choice.variables[j];
  return {{"id", choice.id}, {"permutation", choice.permutation}, {"variables", vars}};
}

}  // namespace

nlohmann::ordered_json layout_json(int num_sides, const Layout& layout,
                                   const std::vector<SubPatch>& parts) {
  if (!layout.decomposed) {
    nlohmann::ordered_json j = {{"kind", "pattern"}};
    const nlohmann::ordered_json fields = choice_fields(num_sides, layout.pattern);
    for (const auto& item : fields.items()) j[item.key()] = item.value();
    return j;
  }
  nlohmann::ordered_json chords = nlohmann::ordered_json::array();
  for (const auto& c : layout.decomposition.chords) {
    chords.push_back({{"from", end_json(c.from)}, {"to", end_json(c.to)}, {"edges", c.edges}});
  }
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (size_t i = 0; i < layout.decomposition.parts.size() && i < parts.size(); ++i) {
    list.push_back(
        choice_fields(static_cast<int>(parts[i].sides.size()), layout.decomposition.parts[i]));
  }
  return {{"kind", "decomposition"}, {"chords", chords}, {"parts", list}};
}

nlohmann::ordered_json ranked_alternative_json(int num_sides, const RankedLayout& r) {
  nlohmann::ordered_json j;
  if (r.decomposition) {
    j = decomposition_alternative_json(*r.decomposition);
  } else {
    j = choice_json(num_sides, r.layout.pattern);
    j["faces"] = r.face_count;
    j["vertices"] = r.vertex_count;
    j["relaxed"] = r.relaxed;
  }
  j["max_valence"] = r.rank.max_valence;
  j["valence_excess"] = r.rank.valence_excess;
  if (r.quality) j["quality"] = quality_json(*r.quality);
  if (!r.decomposition) j["layout"] = layout_json(num_sides, r.layout);
  return j;
}

nlohmann::ordered_json layout_controls_json(const LayoutControls& c) {
  nlohmann::ordered_json vars = nlohmann::ordered_json::object();
  for (size_t k = 0; k < c.names.size(); ++k) {
    vars[c.names[k]] = {{"value", c.values[k]},
                        {"increase", static_cast<bool>(c.can_increase[k])},
                        {"decrease", static_cast<bool>(c.can_decrease[k])}};
  }
  nlohmann::ordered_json transfers = nlohmann::ordered_json::array();
  for (const auto& [from, to] : c.transfers) transfers.push_back({{"from", from}, {"to", to}});
  return {{"variables", vars}, {"transfers", transfers}};
}

nlohmann::ordered_json decomposition_json(const std::vector<SubPatch>& parts) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& part : parts) {
    std::vector<int> corners;
    for (const auto& side : part.boundary) corners.push_back(side.front());
    out.push_back({{"sides", part.sides},
                   {"corners", corners},
                   {"pattern", choice_json(static_cast<int>(part.sides.size()), part.choice)}});
  }
  return out;
}

nlohmann::ordered_json chords_json(const std::vector<Chord>& chords) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& c : chords) out.push_back({{"from", c.from}, {"to", c.to}, {"edges", c.edges}});
  return out;
}

nlohmann::ordered_json decomposition_alternative_json(const Decomposition& d) {
  const int n = static_cast<int>(d.sides.size());
  const nlohmann::ordered_json layout = layout_json(n, Layout{true, {}, d.layout}, d.parts);
  nlohmann::ordered_json j = decomposition_pattern_json(d.irregular_count, layout);
  j.erase("layout");
  j["faces"] = d.topology.faces.size();
  j["vertices"] = d.topology.num_vertices;
  j["relaxed"] = false;
  j["plain"] = d.corner_fan;
  j["decomposition"] = decomposition_json(d.parts);
  j["chords"] = chords_json(d.chords);
  j["layout"] = layout;
  return j;
}

nlohmann::ordered_json result_json(const Quadrangulation& q) {
  const int n = static_cast<int>(q.sides.size());
  nlohmann::ordered_json verts = nlohmann::ordered_json::array();
  for (const auto& v : q.mesh.vertices) verts.push_back({v[0], v[1], v[2]});
  nlohmann::ordered_json faces = nlohmann::ordered_json::array();
  for (const auto& f : q.mesh.faces) {
    if (face_size(f) == 3) {
      faces.push_back({f[0], f[1], f[2]});
    } else {
      faces.push_back({f[0], f[1], f[2], f[3]});
    }
  }
  nlohmann::ordered_json sing = nlohmann::ordered_json::array();
  for (const auto& s : q.singularities)
    sing.push_back({{"vertex", s.vertex}, {"valence", s.valence}});
  nlohmann::ordered_json out = {{"sides", q.sides}};
  const nlohmann::ordered_json layout = layout_json(n, q.layout, q.decomposition);
  if (q.pattern) {
    out["pattern"] = choice_json(n, q.choice);
  } else {
    out["pattern"] = decomposition_pattern_json(q.irregular_count, layout);
    out["decomposition"] = decomposition_json(q.decomposition);
    out["chords"] = chords_json(q.chords);
  }
  out["layout"] = layout;
  out["mesh"] = {
      {"vertices", verts}, {"faces", faces}, {"corners", q.mesh.corners}, {"sides", q.mesh.sides}};
  out["singularities"] = sing;
  if (!q.triangles.empty()) out["triangles"] = q.triangles;
  if (!q.extended_sides.empty()) out["extended_sides"] = q.extended_sides;
  if (q.quality) out["quality"] = quality_json(*q.quality);
  return out;
}

nlohmann::ordered_json corner_score_json(const CornerScore& score) {
  auto number = [](const std::optional<double>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
  };
  return {{"irregular", score.irregular},
          {"interior_irregular", score.interior_irregular},
          {"loop_irregular", score.loop_irregular},
          {"min_scaled_jacobian", number(score.min_scaled_jacobian)},
          {"mean_scaled_jacobian", number(score.mean_scaled_jacobian)}};
}

nlohmann::ordered_json corner_choice_json(const CornerChoice& choice, const QuadMesh& mesh) {
  auto set_json = [](const CornerSet& c) {
    return nlohmann::ordered_json{
        {"corners", c.corners}, {"sides", c.sides}, {"score", corner_score_json(c.score)}};
  };
  nlohmann::ordered_json out = set_json(choice.chosen);
  // The mesh vertex of every loop point: the boundary runs from loop point corners[0] on.
  std::vector<int> boundary;
  for (const auto& side : mesh.sides) boundary.insert(boundary.end(), side.begin(), side.end() - 1);
  std::vector<int> vertices(boundary.size(), -1);
  const size_t first = choice.chosen.corners.empty() ? 0 : choice.chosen.corners[0];
  for (size_t p = 0; p < boundary.size(); ++p) {
    vertices[(first + p) % boundary.size()] = boundary[p];
  }
  out["vertices"] = vertices;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& a : choice.alternatives) list.push_back(set_json(a));
  out["alternatives"] = list;
  return out;
}

nlohmann::ordered_json quality_json(const QualityReport& r) {
  return {{"min_scaled_jacobian", r.min_scaled_jacobian},
          {"mean_scaled_jacobian", r.mean_scaled_jacobian},
          {"poor_quads", r.poor_quads},
          {"free_poor_quads", r.free_poor_quads},
          {"inverted_quads", r.inverted_quads},
          {"forced_nonconvex_quads", r.forced_nonconvex_quads},
          {"straight_corners", r.straight_corners},
          {"max_valence", r.max_valence},
          {"triangles", r.triangles},
          {"poor_faces", r.poor_faces},
          {"inverted_faces", r.inverted_faces},
          {"forced_nonconvex_faces", r.forced_nonconvex_faces}};
}

namespace {

// "00" "01" ... "99": two digits at a time.
constexpr auto kDigitPairs = [] {
  std::array<char, 200> pairs{};
  for (int i = 0; i < 100; ++i) {
    pairs[2 * i] = static_cast<char>('0' + i / 10);
    pairs[2 * i + 1] = static_cast<char>('0' + i % 10);
  }
  return pairs;
}();

// The number of decimal digits of v > 0.
int digit_count(std::uint64_t v) {
  static constexpr std::uint64_t kPowers[] = {1ull,
                                              10ull,
                                              100ull,
                                              1000ull,
                                              10000ull,
                                              100000ull,
                                              1000000ull,
                                              10000000ull,
                                              100000000ull,
                                              1000000000ull,
                                              10000000000ull,
                                              100000000000ull,
                                              1000000000000ull,
                                              10000000000000ull,
                                              100000000000000ull,
                                              1000000000000000ull,
                                              10000000000000000ull,
                                              100000000000000000ull,
                                              1000000000000000000ull,
                                              10000000000000000000ull};
  // bits * log10(2), rounded down or one too high; the table settles which.
  const int t = (64 - std::countl_zero(v)) * 1233 >> 12;
  return t + 1 - (v < kPowers[t]);
}

// Writes the eight decimal digits of v < 10^8 (leading zeros included) at p.
void write_eight_digits(char* p, std::uint32_t v) {
  const std::uint32_t high = v / 10000, low = v % 10000;
  std::memcpy(p, kDigitPairs.data() + 2 * (high / 100), 2);
  std::memcpy(p + 2, kDigitPairs.data() + 2 * (high % 100), 2);
  std::memcpy(p + 4, kDigitPairs.data() + 2 * (low / 100), 2);
  std::memcpy(p + 6, kDigitPairs.data() + 2 * (low % 100), 2);
}

// Writes the decimal digits of v so that they end just before `end`: eight at a time in 32-bit
// arithmetic, then two at a time.
void write_digits_before(char* end, std::uint64_t v) {
  while (v >= 100000000) {
    end -= 8;
    write_eight_digits(end, static_cast<std::uint32_t>(v % 100000000));
    v /= 100000000;
  }
  auto w = static_cast<std::uint32_t>(v);
  while (w >= 100) {
    end -= 2;
    std::memcpy(end, kDigitPairs.data() + 2 * (w % 100), 2);
    w /= 100;
  }
  if (w >= 10) {
    std::memcpy(end - 2, kDigitPairs.data() + 2 * w, 2);
  } else {
    end[-1] = static_cast<char>('0' + w);
  }
}

}  // namespace

char* write_json_number(char* p, double v) {
  if (!std::isfinite(v)) {
    std::memcpy(p, "null", 4);
    return p + 4;
  }
  if (std::signbit(v)) {
    *p++ = '-';
    v = -v;
  }
  if (v == 0) {
    std::memcpy(p, "0.0", 3);
    return p + 3;
  }
  // The shortest digits that read back as v, the closest to v of those (fmt's Dragonbox; the
  // digits std::to_chars gives too): v = significand * 10^exponent.
  const auto shortest = fmt::detail::dragonbox::to_decimal(v);
  std::uint64_t significand = shortest.significand;
  int exponent = shortest.exponent;
  while (significand % 10 == 0) {
    significand /= 10;
    ++exponent;
  }
  const int len = digit_count(significand);
  // Laid out as nlohmann's dump lays out numbers: fixed notation from 1e-4 to below 1e15 (a
  // ".0" on whole numbers), otherwise d.ddd, 'e', a sign and at least two exponent digits.
  // Some branches write a few bytes past the text's end (within kMaxJsonNumber).
  const int point = len + exponent;  // where the decimal point falls, counted from the first digit
  constexpr int kMaxPoint = 15, kMinPoint = -3;
  if (len <= point && point <= kMaxPoint) {  // a whole number: ddd000.0
    write_digits_before(p + len, significand);
    p += len;
    std::memset(p, '0', point - len);
    p += point - len;
    *p++ = '.';
    *p++ = '0';
  } else if (0 < point && point <= kMaxPoint) {     // ddd.ddd: the digits, then the integer part
    write_digits_before(p + len + 1, significand);  // moved one place to the left
    for (int i = 0; i < point; ++i) p[i] = p[i + 1];
    p[point] = '.';
    p += len + 1;
  } else if (kMinPoint <= point && point <= 0) {  // 0.000ddd
    std::memcpy(p, "0.000", 5);
    p += 2 - point;
    write_digits_before(p + len, significand);
    p += len;
  } else {  // d.ddde+XX
    write_digits_before(p + len + 1, significand);
    p[0] = p[1];
    if (len > 1) {
      p[1] = '.';
      p += len + 1;
    } else {
      p += 1;
    }
    *p++ = 'e';
    int e = point - 1;
    *p++ = e < 0 ? '-' : '+';
    if (e < 0) e = -e;
    if (e >= 100) *p++ = static_cast<char>('0' + e / 100);
    *p++ = static_cast<char>('0' + e / 10 % 10);
    *p++ = static_cast<char>('0' + e % 10);
  }
  return p;
}

void append_json_number(std::string& out, double v) {
  char text[kMaxJsonNumber];
  out.append(text, write_json_number(text, v));
}

namespace {

// The writers below append the result body as the tree dump of result_json would write it:
// the same fields in the same order, numbers through append_json_number.
// The decimal text of v at p (at most 20 characters); returns its end. Most integers of an
// answer (vertex ids, counts) are small and non-negative.
char* write_int(char* p, long long v) {
  if (v >= 0 && v < 10) {
    *p = static_cast<char>('0' + v);
    return p + 1;
  }
  if (v >= 10 && v < 100) {
    p[0] = static_cast<char>('0' + v / 10);
    p[1] = static_cast<char>('0' + v % 10);
    return p + 2;
  }
  return std::to_chars(p, p + 20, v).ptr;
}

void put_int(std::string& out, long long v) {
  char buf[20];
  out.append(buf, write_int(buf, v));
}

// A JSON string; every name written here is the catalogue's or ours (ASCII), but quotes,
// backslashes and control characters are escaped all the same.
void put_string(std::string& out, std::string_view text) {
  out += '"';
  for (char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  out += '"';
}

// [a,b,...]: written in pieces of up to kChunk values through a local buffer.
template <class Ints>
void put_int_array(std::string& out, const Ints& values) {
  constexpr size_t kChunk = 16;
  char buf[kChunk * 21 + 2];
  char* p = buf;
  *p++ = '[';
  size_t k = 0;
  for (auto v : values) {
    if (k) *p++ = ',';
    p = write_int(p, v);
    if (++k % kChunk == 0) {
      out.append(buf, p);
      p = buf;
    }
  }
  *p++ = ']';
  out.append(buf, p);
}

// {"name": value, ...} of a choice's variables.
void put_variables(std::string& out, const Pattern& p, const PatternChoice& choice) {
  out += '{';
  for (int j = 0; j < p.num_params; ++j) {
    if (j) out += ',';
    put_string(out, p.data.parameters[j]);
    out += ':';
    put_int(out, choice.variables[j]);
  }
  out += '}';
}

// choice_json's text.
void put_choice(std::string& out, int num_sides, const PatternChoice& choice) {
  const Pattern* p = find_pattern(num_sides, choice.id);
  out += "{\"id\":";
  put_int(out, choice.id);
  out += ",\"key\":";
  put_string(out, p->key());
  out += ",\"permutation\":";
  put_int(out, choice.permutation);
  out += ",\"variables\":";
  put_variables(out, *p, choice);
  out += ",\"irregular_vertices\":";
  put_int(out, p->irregular_count());
  out += '}';
}

// choice_fields' members (no braces).
void put_choice_fields(std::string& out, int num_sides, const PatternChoice& choice) {
  const Pattern* p = find_pattern(num_sides, choice.id);
  out += "\"id\":";
  put_int(out, choice.id);
  out += ",\"permutation\":";
  put_int(out, choice.permutation);
  out += ",\"variables\":";
  put_variables(out, *p, choice);
}

void put_chord_end(std::string& out, const ChordEnd& e) {
  if (e.kind == ChordEnd::Kind::kBoundary) {
    out += "{\"boundary\":";
    put_int(out, e.vertex);
    out += '}';
    return;
  }
  out += "{\"chord\":";
  put_int(out, e.chord);
  out += ",\"at\":";
  put_int(out, e.at);
  out += e.left ? ",\"side\":\"left\"}" : ",\"side\":\"right\"}";
}

// layout_json's text.
void put_layout(std::string& out, int num_sides, const Layout& layout,
                const std::vector<SubPatch>& parts) {
  if (!layout.decomposed) {
    out += "{\"kind\":\"pattern\",";
    put_choice_fields(out, num_sides, layout.pattern);
    out += '}';
    return;
  }
  out += "{\"kind\":\"decomposition\",\"chords\":[";
  const auto& chords = layout.decomposition.chords;
  for (size_t i = 0; i < chords.size(); ++i) {
    if (i) out += ',';
    out += "{\"from\":";
    put_chord_end(out, chords[i].from);
    out += ",\"to\":";
    put_chord_end(out, chords[i].to);
    out += ",\"edges\":";
    put_int(out, chords[i].edges);
    out += '}';
  }
  out += "],\"parts\":[";
  for (size_t i = 0; i < layout.decomposition.parts.size() && i < parts.size(); ++i) {
    if (i) out += ',';
    out += '{';
    put_choice_fields(out, static_cast<int>(parts[i].sides.size()), layout.decomposition.parts[i]);
    out += '}';
  }
  out += "]}";
}

void put_quality(std::string& out, const QualityReport& r) {
  out += "{\"min_scaled_jacobian\":";
  append_json_number(out, r.min_scaled_jacobian);
  out += ",\"mean_scaled_jacobian\":";
  append_json_number(out, r.mean_scaled_jacobian);
  out += ",\"poor_quads\":";
  put_int(out, r.poor_quads);
  out += ",\"free_poor_quads\":";
  put_int(out, r.free_poor_quads);
  out += ",\"inverted_quads\":";
  put_int(out, r.inverted_quads);
  out += ",\"forced_nonconvex_quads\":";
  put_int(out, r.forced_nonconvex_quads);
  out += ",\"straight_corners\":";
  put_int(out, r.straight_corners);
  out += ",\"max_valence\":";
  put_int(out, r.max_valence);
  out += ",\"triangles\":";
  put_int(out, r.triangles);
  out += ",\"poor_faces\":";
  put_int_array(out, r.poor_faces);
  out += ",\"inverted_faces\":";
  put_int_array(out, r.inverted_faces);
  out += ",\"forced_nonconvex_faces\":";
  put_int_array(out, r.forced_nonconvex_faces);
  out += '}';
}

}  // namespace

std::string result_json_text(const Quadrangulation& q, const nlohmann::ordered_json* extra_fields) {
  const int n = static_cast<int>(q.sides.size());
  std::string out;
  out.reserve(512 + q.mesh.vertices.size() * 64 + q.mesh.faces.size() * 24);
  out += "{\"sides\":";
  put_int_array(out, q.sides);
  out += ",\"pattern\":";
  if (q.pattern) {
    put_choice(out, n, q.choice);
  } else {
    out +=
        "{\"id\":null,\"key\":\"decomposition\",\"permutation\":null,\"variables\":{},"
        "\"irregular_vertices\":";
    put_int(out, q.irregular_count);
    out += ",\"layout\":";
    put_layout(out, n, q.layout, q.decomposition);
    out += "},\"decomposition\":[";
    for (size_t i = 0; i < q.decomposition.size(); ++i) {
      const SubPatch& part = q.decomposition[i];
      if (i) out += ',';
      out += "{\"sides\":";
      put_int_array(out, part.sides);
      out += ",\"corners\":[";
      for (size_t k = 0; k < part.boundary.size(); ++k) {
        if (k) out += ',';
        put_int(out, part.boundary[k].front());
      }
      out += "],\"pattern\":";
      put_choice(out, static_cast<int>(part.sides.size()), part.choice);
      out += '}';
    }
    out += "],\"chords\":[";
    for (size_t i = 0; i < q.chords.size(); ++i) {
      if (i) out += ',';
      out += "{\"from\":";
      put_int(out, q.chords[i].from);
      out += ",\"to\":";
      put_int(out, q.chords[i].to);
      out += ",\"edges\":";
      put_int(out, q.chords[i].edges);
      out += '}';
    }
    out += ']';
  }
  out += ",\"layout\":";
  put_layout(out, n, q.layout, q.decomposition);
  out += ",\"mesh\":{\"vertices\":[";
  for (size_t i = 0; i < q.mesh.vertices.size(); ++i) {
    if (i) out += ',';
    const auto& v = q.mesh.vertices[i];
    char text[3 * kMaxJsonNumber + 4];
    char* p = text;
    *p++ = '[';
    p = write_json_number(p, v[0]);
    *p++ = ',';
    p = write_json_number(p, v[1]);
    *p++ = ',';
    p = write_json_number(p, v[2]);
    *p++ = ']';
    out.append(text, p);
  }
  out += "],\"faces\":[";
  for (size_t i = 0; i < q.mesh.faces.size(); ++i) {
    if (i) out += ',';
    const Quad& f = q.mesh.faces[i];
    put_int_array(out, std::span<const int>(f.data(), face_size(f)));
  }
  out += "],\"corners\":";
  put_int_array(out, q.mesh.corners);
  out += ",\"sides\":[";
  for (size_t i = 0; i < q.mesh.sides.size(); ++i) {
    if (i) out += ',';
    put_int_array(out, q.mesh.sides[i]);
  }
  out += "]},\"singularities\":[";
  for (size_t i = 0; i < q.singularities.size(); ++i) {
    if (i) out += ',';
    out += "{\"vertex\":";
    put_int(out, q.singularities[i].vertex);
    out += ",\"valence\":";
    put_int(out, q.singularities[i].valence);
    out += '}';
  }
  out += ']';
  if (!q.triangles.empty()) {
    out += ",\"triangles\":";
    put_int_array(out, q.triangles);
  }
  if (!q.extended_sides.empty()) {
    out += ",\"extended_sides\":";
    put_int_array(out, q.extended_sides);
  }
  if (q.quality) {
    out += ",\"quality\":";
    put_quality(out, *q.quality);
  }
  if (extra_fields) {
    static const char* const kOwn[] = {"sides",          "pattern", "decomposition", "chords",
                                       "layout",         "mesh",    "singularities", "triangles",
                                       "extended_sides", "quality"};
    for (const auto& item : extra_fields->items()) {
      if (std::find(std::begin(kOwn), std::end(kOwn), item.key()) != std::end(kOwn)) {
        // Replacing one of our own fields: fall back to the tree (never done by the handlers).
        nlohmann::ordered_json body = result_json(q);
        for (const auto& e : extra_fields->items()) body[e.key()] = e.value();
        return dump(body);
      }
      out += ',';
      out += dump(nlohmann::ordered_json(item.key()));
      out += ':';
      out += dump(item.value());
    }
  }
  out += '}';
  return out;
}

nlohmann::ordered_json alternative_json(int num_sides, const Alternative& a) {
  nlohmann::ordered_json j = choice_json(num_sides, a.choice);
  j["faces"] = a.face_count;
  j["vertices"] = a.vertex_count;
  j["relaxed"] = a.relaxed;
  return j;
}

nlohmann::ordered_json controls_json(int num_sides, const PatternChoice& choice,
                                     const Controls& c) {
  const Pattern* p = find_pattern(num_sides, choice.id);
  nlohmann::ordered_json vars = nlohmann::ordered_json::object();
  for (int j = 0; j < p->num_params; ++j) {
    vars[p->data.parameters[j]] = {{"increase", static_cast<bool>(c.can_increase[j])},
                                   {"decrease", static_cast<bool>(c.can_decrease[j])}};
  }
  nlohmann::ordered_json transfers = nlohmann::ordered_json::array();
  for (const auto& t : c.transfers) {
    transfers.push_back({{"from", p->data.parameters[t.from]}, {"to", p->data.parameters[t.to]}});
  }
  return {{"variables", vars}, {"transfers", transfers}};
}

std::string to_obj(const QuadMesh& mesh) {
  std::string out = "# quadpatch quad mesh\n";
  out.reserve(mesh.vertices.size() * 40 + mesh.faces.size() * 30);
  char buf[128];
  for (const auto& v : mesh.vertices) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", v[0], v[1], v[2]);
    out += buf;
  }
  for (const auto& f : mesh.faces) {
    if (face_size(f) == 3) {
      std::snprintf(buf, sizeof buf, "f %d %d %d\n", f[0] + 1, f[1] + 1, f[2] + 1);
    } else {
      std::snprintf(buf, sizeof buf, "f %d %d %d %d\n", f[0] + 1, f[1] + 1, f[2] + 1, f[3] + 1);
    }
    out += buf;
  }
  return out;
}

namespace {

const char* valence_colour(int valence) {
  switch (valence) {
    case 3:
      return "#2f6fdf";  // blue, as in the paper
    case 5:
      return "#f2c400";  // yellow, as in the paper
    case 2:
      return "#1faa59";
    case 6:
      return "#e0441b";
    default:
      return "#9b30d9";
  }
}

}  // namespace

std::string to_svg(const Quadrangulation& q) {
  const auto& verts = q.mesh.vertices;
  double lo_x = std::numeric_limits<double>::max(), lo_y = lo_x;
  double hi_x = std::numeric_limits<double>::lowest(), hi_y = hi_x;
  for (const auto& v : verts) {
    lo_x = std::min(lo_x, v[0]);
    hi_x = std::max(hi_x, v[0]);
    lo_y = std::min(lo_y, v[1]);
    hi_y = std::max(hi_y, v[1]);
  }
  const double extent = std::max({hi_x - lo_x, hi_y - lo_y, 1e-9});
  const double size = 512, margin = 24, scale = (size - 2 * margin) / extent;
  auto px = [&](const Vec3& v) { return margin + (v[0] - lo_x) * scale; };
  auto py = [&](const Vec3& v) { return size - margin - (v[1] - lo_y) * scale; };  // y up
  const double dot =
      std::clamp(160.0 / std::sqrt(static_cast<double>(verts.size()) + 1.0), 2.0, 7.0);
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%g\" height=\"%g\" viewBox=\"0 "
                "0 %g %g\">\n",
                size, size, size, size);
  out += buf;
  out +=
      "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n<g class=\"faces\" "
      "fill=\"#dfe8f5\" stroke=\"#33415c\" "
      "stroke-width=\"1\" stroke-linejoin=\"round\">\n";
  for (const auto& f : q.mesh.faces) {
    out += "<polygon points=\"";
    for (int k = 0; k < face_size(f); ++k) {
      std::snprintf(buf, sizeof buf, "%s%.2f,%.2f", k ? " " : "", px(verts[f[k]]), py(verts[f[k]]));
      out += buf;
    }
    out += "\"/>\n";
  }
  out += "</g>\n<g class=\"corners\" fill=\"none\" stroke=\"#d7263d\" stroke-width=\"2\">\n";
  for (int c : q.mesh.corners) {
    std::snprintf(buf, sizeof buf, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\"/>\n", px(verts[c]),
                  py(verts[c]), dot + 2);
    out += buf;
  }
  out += "</g>\n<g class=\"singularities\" stroke=\"#000000\" stroke-width=\"0.8\">\n";
  for (const auto& s : q.singularities) {
    std::snprintf(buf, sizeof buf,
                  "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"%s\" data-valence=\"%d\"/>\n",
                  px(verts[s.vertex]), py(verts[s.vertex]), dot, valence_colour(s.valence),
                  s.valence);
    out += buf;
  }
  out += "</g>\n</svg>\n";
  return out;
}

}  // namespace qp::api
