#include "wall_spec.h"

#include "keyword_list.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace pkddem {

namespace {

constexpr double kPi = 3.14159265358979323846;

bool to_number(const std::string &word, double &value)
{
  char *end = nullptr;
  errno = 0;
  value = std::strtod(word.c_str(), &end);
  return end != word.c_str() && *end == '\0' && errno == 0 && std::isfinite(value);
}

// the wall types, in the order the docs list them
const std::vector<std::pair<std::string, WallType>> &wall_type_table()
{
  static const std::vector<std::pair<std::string, WallType>> types = {
      {"plane", WallType::Plane},
      {"disk", WallType::Disk},
      {"rectangle", WallType::Rectangle},
      {"triangle", WallType::Triangle},
      {"cylinder-infinite", WallType::CylinderInfinite},
      {"cylinder-finite", WallType::CylinderFinite},
      {"shell", WallType::Shell}};
  return types;
}

const WallKeyword *find_wall_keyword(const std::string &name)
{
  for (const WallKeyword &k : wall_keywords())
    if (name == k.name) return &k;
  return nullptr;
}

}    // namespace

const std::vector<std::string> &wall_type_names()
{
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto &type : wall_type_table()) out.push_back(type.first);
    return out;
  }();
  return names;
}

const char *wall_type_name(WallType type)
{
  for (const auto &entry : wall_type_table())
    if (entry.second == type) return entry.first.c_str();
  return "wall";
}

// pkdgrav's tokens, with the material keywords of pair_coeff ssdem (ssdem_keywords()) and
// pkdgrav's names for them
const std::vector<WallKeyword> &wall_keywords()
{
  using K = WallKeywordKind;
  static const std::vector<WallKeyword> keywords = [] {
    std::vector<WallKeyword> out = {
        {"origin", 3, K::Geometry, ""},      {"orient", 3, K::Geometry, ""},
        {"vertex1", 3, K::Geometry, ""},     {"vertex2", 3, K::Geometry, ""},
        {"radius", 1, K::Geometry, ""},      {"hole-radius", 1, K::Geometry, ""},
        {"length", 1, K::Geometry, ""},      {"taper", 1, K::Geometry, ""},
        {"open-angle", 1, K::Geometry, ""},  {"velocity", 3, K::Motion, ""},
        {"osc-ampl", 1, K::Motion, ""},      {"osc-freq", 1, K::Motion, ""},
        {"osc-vec", 3, K::Motion, ""},       {"osc-phase", 1, K::Motion, ""},
        {"ang-speed", 1, K::Motion, ""}};
    const std::vector<SsdemKeyword> &material = ssdem_keywords();
    for (const SsdemKeyword &k : material)
      if (k.value) out.push_back({k.name, 1, K::Material, k.name});
    for (const SsdemKeyword &k : material)
      if (k.value && k.pkdgrav) out.push_back({k.pkdgrav, 1, K::Material, k.name});
    for (const SsdemKeyword &k : material)
      if (k.flag) out.push_back({k.name, 0, K::Material, k.name});
    out.push_back({"transparency", 1, K::Display, ""});
    out.push_back({"color", 1, K::Display, ""});
    return out;
  }();
  return keywords;
}

std::vector<std::string> wall_keyword_names()
{
  std::vector<std::string> names;
  for (const WallKeyword &k : wall_keywords()) names.push_back(k.name);
  return names;
}

namespace {

// parse_wall's work; `where` follows the keyword being read
std::string parse_wall_words(const std::vector<std::string> &words, WallSpec &out,
                             std::size_t &where)
{
  out = WallSpec();
  where = 1;
  if (words.size() < 2 || words[0] != "type")
    return "a wall starts with 'type NAME' (" + keyword_list(wall_type_names()) + ")";
  const auto &types = wall_type_table();
  const auto type = std::find_if(types.begin(), types.end(),
                                 [&](const auto &t) { return t.first == words[1]; });
  if (type == types.end())
    return "unknown wall type " + words[1] + "; valid wall types: " +
        keyword_list(wall_type_names());
  out.geometry.type = type->second;
  bool has_orient = false;

  std::size_t k = 2;
  auto numbers = [&](const std::string &key, int count, double *values) -> std::string {
    if (k + count > words.size())
      return "keyword " + key + " needs " + std::to_string(count) + " value" +
          (count > 1 ? "s" : "");
    for (int n = 0; n < count; n++)
      if (!to_number(words[k + n], values[n]))
        return "value of " + key + " is not a number: " + words[k + n];
    k += count;
    return "";
  };

  while (k < words.size()) {
    where = k;
    const std::string key = words[k++];
    const WallKeyword *entry = find_wall_keyword(key);
    if (!entry)
      return "unknown wall keyword " + key + "; valid keywords: " +
          keyword_list(wall_keyword_names());
    double v[3] = {0.0, 0.0, 0.0};
    std::string problem = numbers(key, entry->values, v);
    if (!problem.empty()) return problem;
    WallGeometry &g = out.geometry;
    WallMotion &m = out.motion;
    const Vec3 vec{v[0], v[1], v[2]};
    if (entry->kind == WallKeywordKind::Material && entry->values == 0) {
      problem = out.material.set_flag(entry->material);
      if (!problem.empty()) return key + ": " + problem;
    } else if (entry->kind == WallKeywordKind::Material) {
      // en and et under the hard-sphere rule, the wider: a wall may become one of fix hsdem's
      // (fix wall/pkd checks a soft wall's under the soft-sphere rule at its init)
      problem = out.material.set(entry->material, v[0], RestitutionLaw::HardSphere);
      if (!problem.empty()) return key + ": " + problem;
    } else if (key == "origin") g.origin = vec;
    else if (key == "orient") {
      g.orient = vec;
      has_orient = true;
    }
    else if (key == "vertex1") g.vertex1 = vec;
    else if (key == "vertex2") g.vertex2 = vec;
    else if (key == "radius") g.radius = v[0];
    else if (key == "hole-radius") g.hole_radius = v[0];
    else if (key == "length") g.length = v[0];
    else if (key == "taper") g.taper = v[0];
    else if (key == "open-angle") g.open_angle = v[0] * kPi / 180.0;
    else if (key == "velocity") m.velocity = vec;
    else if (key == "osc-ampl") m.osc_ampl = v[0];
    else if (key == "osc-freq") m.osc_freq = v[0];
    else if (key == "osc-vec") {
      if (!unit_of_any_length(vec, m.osc_vec)) return "osc-vec must be a nonzero vector";
    }
    else if (key == "osc-phase") m.osc_phase = v[0] * kPi / 180.0;
    else if (key == "ang-speed") m.ang_speed = v[0];
    else if (key == "transparency") {
      if (v[0] < 0.0 || v[0] > 1.0) return "transparency must lie in [0,1], not " + words[k - 1];
      out.transparency = v[0];
    }
    else if (key == "color") out.color = static_cast<int>(v[0]);
    else return "wall keyword " + key + " is in the table but not read (a bug)";
  }

  where = 1;
  WallGeometry &g = out.geometry;
  if ((g.type == WallType::Rectangle || g.type == WallType::Triangle) && !has_orient) {
    const Vec3 n = cross(g.vertex1, g.vertex2);
    if (norm(n) > 0.0) g.orient = n;
  }
  normalize_wall(g);
  const std::string problem = check_wall(g);
  if (!problem.empty()) return words[1] + ": " + problem;
  if (out.motion.osc_ampl != 0.0 && !(out.motion.osc_freq > 0.0))
    return "osc-ampl needs osc-freq > 0";
  return "";
}

}    // namespace

std::string parse_wall(const std::vector<std::string> &words, WallSpec &out,
                       std::size_t *bad_word)
{
  std::size_t where = 0;
  const std::string problem = parse_wall_words(words, out, where);
  if (bad_word) *bad_word = words.empty() ? 0 : std::min(where, words.size() - 1);
  return problem;
}

bool read_wall_file(const std::string &path, std::vector<WallSpec> &walls, std::string &error)
{
  if (std::filesystem::is_directory(path)) {
    error = "wall file " + path + " is a directory";
    return false;
  }
  std::ifstream in(path);
  if (!in) {
    error = "cannot open wall file " + path;
    return false;
  }
  // words, with the line each came from, so that an error names its block's first line
  std::vector<std::pair<std::string, int>> words;
  std::string line;
  for (int lineno = 1; std::getline(in, line); lineno++) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream ws(line);
    for (std::string w; ws >> w;) words.emplace_back(w, lineno);
  }
  walls.clear();
  std::size_t k = 0;
  if (words.empty()) {
    error = path + ": no walls";
    return false;
  }
  while (k < words.size()) {
    if (words[k].first != "wall") {
      error = path + ":" + std::to_string(words[k].second) + ": expected 'wall', found " +
          words[k].first;
      return false;
    }
    const std::size_t first = ++k;
    std::vector<std::string> block;
    for (; k < words.size() && words[k].first != "wall"; k++) block.push_back(words[k].first);
    WallSpec spec;
    std::size_t bad = 0;
    const std::string problem = parse_wall(block, spec, &bad);
    if (!problem.empty()) {
      const int line = block.empty() ? words[first - 1].second : words[first + bad].second;
      error = path + ":" + std::to_string(line) + ": " + problem;
      return false;
    }
    walls.push_back(spec);
  }
  return true;
}

}    // namespace pkddem
