#include "ssdem_material.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

namespace pkddem {

namespace {
std::string format_value(double v)
{
  std::ostringstream s;
  s << v;
  return s.str();
}

// The registry's entry of `key` (its index in ssdem_keywords()), or -1.
int keyword_index(const std::string &key)
{
  const std::vector<SsdemKeyword> &keywords = ssdem_keywords();
  for (std::size_t k = 0; k < keywords.size(); k++)
    if (key == keywords[k].name) return static_cast<int>(k);
  return -1;
}
}    // namespace

const std::vector<SsdemKeyword> &ssdem_keywords()
{
  static const std::vector<SsdemKeyword> keywords = [] {
    std::vector<std::pair<int, SsdemKeyword>> ordered;
    SsdemLawTerms::each([&](auto *term) {
      using Term = std::remove_pointer_t<decltype(term)>;
      for (const auto &k : Term::keywords) {
        double SsdemMaterial::*value = nullptr;
        bool SsdemMaterial::*flag = nullptr;
        if (k.value) value = k.value;
        if (k.flag) flag = k.flag;
        ordered.push_back({k.order, {k.name, k.pkdgrav, k.rule, value, flag}});
      }
    });
    std::sort(ordered.begin(), ordered.end(),
              [](const auto &a, const auto &b) { return a.first < b.first; });
    std::vector<SsdemKeyword> out;
    for (const auto &entry : ordered) out.push_back(entry.second);
    return out;
  }();
  return keywords;
}

const std::vector<std::string> &ssdem_material_keywords()
{
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const SsdemKeyword &k : ssdem_keywords())
      if (k.value) out.push_back(k.name);
    return out;
  }();
  return names;
}

std::string restitution_problem(const std::string &key, double value, RestitutionLaw law)
{
  const bool soft = law == RestitutionLaw::SoftSphere;
  const double low = key == "et" && !soft ? -1.0 : 0.0;
  const bool low_open = soft;    // (0,1] for soft contacts, [0,1] and [-1,1] for hard ones
  if (std::isfinite(value) && (low_open ? value > low : value >= low) && value <= 1.0) return "";
  return key + " must lie in " + (low_open ? "(" : "[") + format_value(low) + ",1], not " +
      format_value(value) +
      (soft ? " (soft-sphere contacts: pair_style ssdem, and fix wall/pkd under it; en 0 and et < 0"
              " are for fix hsdem's hard-sphere collisions)"
            : " (hard-sphere collisions: fix hsdem, and the fix wall/pkd walls it uses)");
}

bool SsdemMaterialSpec::is_keyword(const std::string &key) const
{
  const int k = keyword_index(key);
  return k >= 0 && ssdem_keywords()[k].value;
}

std::string SsdemMaterialSpec::set(const std::string &key, double value, RestitutionLaw law)
{
  if (!std::isfinite(value)) return key + " must be finite, not " + format_value(value);
  const int k = keyword_index(key);
  if (k < 0 || !ssdem_keywords()[k].value) return "unknown keyword " + key;
  const SsdemKeyword &keyword = ssdem_keywords()[k];
  given |= 1u << k;
  switch (keyword.rule) {
    case SsdemValueRule::Positive:
      if (value <= 0.0) return key + " must be > 0, not " + format_value(value);
      break;
    case SsdemValueRule::NonNegative:
      if (value < 0.0) return key + " must be >= 0, not " + format_value(value);
      break;
    case SsdemValueRule::Restitution: {
      const std::string problem = restitution_problem(key, value, law);
      if (!problem.empty()) return problem;
      break;
    }
    case SsdemValueRule::Flag:
      break;
  }
  m.*keyword.value = value;
  has_kn |= key == "kn";
  has_kt |= key == "kt";
  return "";
}

std::string SsdemMaterialSpec::restitution_problems(RestitutionLaw law, std::string *key) const
{
  const std::vector<SsdemKeyword> &keywords = ssdem_keywords();
  for (std::size_t k = 0; k < keywords.size(); k++) {
    if (keywords[k].rule != SsdemValueRule::Restitution || !(given & (1u << k))) continue;
    const std::string problem = restitution_problem(keywords[k].name, m.*keywords[k].value, law);
    if (problem.empty()) continue;
    if (key) *key = keywords[k].name;
    return problem;
  }
  return "";
}

bool SsdemMaterialSpec::is_flag(const std::string &key) const
{
  const int k = keyword_index(key);
  return k >= 0 && ssdem_keywords()[k].flag;
}

std::string SsdemMaterialSpec::set_flag(const std::string &key)
{
  if (!is_flag(key)) return "unknown flag " + key;
  const int k = keyword_index(key);
  m.*ssdem_keywords()[k].flag = true;
  given |= 1u << k;
  return "";
}

std::string SsdemMaterialSpec::finish()
{
  if (!has_kn) return "kn is required";
  if (!has_kt) m.kt = 2.0 / 7.0 * m.kn;
  return "";
}

void SsdemMaterialSpec::apply_given(SsdemMaterial &base) const
{
  const std::vector<SsdemKeyword> &keywords = ssdem_keywords();
  for (std::size_t k = 0; k < keywords.size(); k++) {
    if (!(given & (1u << k))) continue;
    if (keywords[k].value) base.*keywords[k].value = m.*keywords[k].value;
    if (keywords[k].flag) base.*keywords[k].flag = true;
  }
  if (has_kn && !has_kt) base.kt = 2.0 / 7.0 * m.kn;
}

SsdemMaterial mix(const SsdemMaterial &a, const SsdemMaterial &b)
{
  SsdemMaterial m;
  for (const SsdemKeyword &k : ssdem_keywords()) {
    if (k.value) m.*k.value = std::sqrt(a.*k.value * b.*k.value);
    if (k.flag) m.*k.flag = a.*k.flag || b.*k.flag;
  }
  return m;
}

namespace {
// LAMMPS's unit styles (the `units` command)
bool is_unit_style(const std::string &name)
{
  for (const char *style : {"lj", "real", "metal", "si", "cgs", "electron", "micro", "nano"})
    if (name == style) return true;
  return false;
}

// The value after `tag` ("UNITS:") among the words of a comment line, or "".
std::string header_tag(const std::string &line, const std::string &tag)
{
  std::istringstream words(line);
  for (std::string w; words >> w;)
    if (w == tag) return words >> w ? w : "";
  return "";
}
}    // namespace

bool read_material_file(const std::string &path, const std::string &run_units,
                        SsdemMaterialFile &out, std::string &error)
{
  std::ifstream in(path);
  if (!in) {
    error = "cannot open material file " + path;
    return false;
  }
  out = SsdemMaterialFile();
  std::string line;
  for (int lineno = 1; std::getline(in, line); lineno++) {
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    const auto hash = line.find('#');
    // the first line's comment is the header, as in LAMMPS potential files
    if (lineno == 1 && hash != std::string::npos) {
      const std::string comment = line.substr(hash + 1);
      out.date = header_tag(comment, "DATE:");
      out.units = header_tag(comment, "UNITS:");
      if (comment.find("UNITS:") != std::string::npos && !is_unit_style(out.units)) {
        error = where + "UNITS: must be followed by a LAMMPS unit style (si, cgs, lj, ...), not '" +
                out.units + "'";
        return false;
      }
    }
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    if (w.empty()) continue;

    if (w[0] == "units") {
      if (w.size() != 2 || !is_unit_style(w[1])) {
        error = where + "expected 'units STYLE' with a LAMMPS unit style (si, cgs, lj, ...)";
        return false;
      }
      if (!out.units.empty() && out.units != w[1]) {
        error = where + "'units " + w[1] + "' contradicts the header's UNITS: " + out.units;
        return false;
      }
      out.units = w[1];
      continue;
    }
    if (w.size() % 2 == 0) {
      error = where + "expected a name followed by keyword value pairs";
      return false;
    }
    if (out.materials.count(w[0])) {
      error = where + "material " + w[0] + " defined twice";
      return false;
    }
    SsdemMaterialSpec spec;
    for (std::size_t k = 1; k < w.size(); k += 2) {
      if (!spec.is_keyword(w[k])) {
        error = where + "unknown keyword " + w[k];
        return false;
      }
      char *end = nullptr;
      errno = 0;
      const double value = std::strtod(w[k + 1].c_str(), &end);
      if (*end != '\0' || errno != 0 || end == w[k + 1].c_str()) {
        error = where + "value of " + w[k] + " is not a number: " + w[k + 1];
        return false;
      }
      const std::string problem = spec.set(w[k], value);
      if (!problem.empty()) {
        error = where + problem;
        return false;
      }
    }
    out.materials[w[0]] = spec;
  }
  if (out.units.empty()) {
    error = path + ": no units: give them in the first line, '# DATE: YYYY-MM-DD UNITS: si', "
                   "as LAMMPS potential files do (or a line 'units si')";
    return false;
  }
  out.stiffness_factor = stiffness_unit_factor(out.units, run_units);
  if (out.stiffness_factor == 0.0) {
    error = path + " is in units " + out.units + " but units " + run_units +
            " are in use, and only si and cgs convert into each other: use a "
            "material file in units " + run_units + ", or give kn, kt, en, ... with pair_coeff "
            "keywords instead of material";
    return false;
  }
  return true;
}

double stiffness_unit_factor(const std::string &from, const std::string &to)
{
  if (from == to) return 1.0;
  // 1 N/m = 1e5 dyne / 100 cm = 1e3 dyne/cm
  if (from == "si" && to == "cgs") return 1.0e3;
  if (from == "cgs" && to == "si") return 1.0e-3;
  return 0.0;
}

}    // namespace pkddem
