// pkddem: building and validating SsdemMaterial from keyword/value pairs, and reading named
// materials from a parameter file (potentials/*.ssdem). Engine-free; errors are returned as text.
#ifndef PKDDEM_CORE_SSDEM_MATERIAL_H
#define PKDDEM_CORE_SSDEM_MATERIAL_H

#include "ssdem_contact.h"

#include <map>
#include <string>
#include <vector>

namespace pkddem {

// The material keywords of the law's terms (ssdem_terms.h), one registry for pair_coeff ssdem,
// material files and wall files: the values (kn kt en et mus mur mut) in the order pair_coeff
// ssdem documents them and its restart records hold them, then the flags (limit_damping).
struct SsdemKeyword {
  const char *name;
  const char *pkdgrav;    // pkdgrav's name in wall files (k_n, epsn, ...), or nullptr
  SsdemValueRule rule;
  double SsdemMaterial::*value;    // nullptr for a flag
  bool SsdemMaterial::*flag;       // nullptr for a value
};
const std::vector<SsdemKeyword> &ssdem_keywords();
// The names of the keywords with a value (not the flags), in order.
const std::vector<std::string> &ssdem_material_keywords();

// Which contact law a coefficient of restitution is for: one rule per law, for pairs and walls
// alike. SoftSphere (pair_style ssdem, and fix wall/pkd's walls under it): en and et in (0,1],
// as pkdgrav's soft-sphere code asserts (the dashpot's C = 2 zeta sqrt(k mu) needs ln e: e = 0
// is critical damping, whose contact never ends, no contact time tau for the timestep rule and
// rolling friction; e < 0 has no dashpot). HardSphere (fix hsdem, and the fix wall/pkd walls it
// collides with): en in [0,1] (0: the normal approach stopped), et in [-1,1] (-1: perfectly
// rough, u_t reversed; 1: smooth), as pkdgrav's hard-sphere collisions.
enum class RestitutionLaw { SoftSphere, HardSphere };

// "" or what is wrong with en or et (key) = value under that law, naming the key, the range,
// the law and the value.
std::string restitution_problem(const std::string &key, double value, RestitutionLaw law);

// A material under construction: remembers which values were given, for defaults and mixing.
struct SsdemMaterialSpec {
  SsdemMaterial m;
  bool has_kn = false, has_kt = false;

  bool is_keyword(const std::string &key) const;
  // Sets one value after checking its range (en and et under `law`); returns "" or what is
  // wrong.
  std::string set(const std::string &key, double value,
                  RestitutionLaw law = RestitutionLaw::SoftSphere);
  // The given en and et checked under `law` (a wall's, read under the wider hard-sphere rule,
  // once it is known to be soft); "" or what is wrong, and then *key, if given, is its key.
  std::string restitution_problems(RestitutionLaw law, std::string *key = nullptr) const;
  // Sets a flag of ssdem_keywords() (limit_damping: the normal force clamped at zero); returns
  // "" or what is wrong.
  std::string set_flag(const std::string &key);
  void set_limit_damping() { set_flag("limit_damping"); }
  bool is_flag(const std::string &key) const;
  // Applies the defaults (kt = 2/7 kn); returns "" or what is missing.
  std::string finish();
  // Overrides `base` with the values that were given (a wall's own material over a particle
  // type's); kn given without kt takes kt = 2/7 kn; limit_damping given turns it on.
  void apply_given(SsdemMaterial &base) const;

 private:
  unsigned given = 0;    // one bit per keyword of ssdem_keywords()
};

// Geometric-mean mixing of two finished materials, for type pairs I != J not given;
// limit_damping if either has it (as LAMMPS's pair granular mixes it).
SsdemMaterial mix(const SsdemMaterial &a, const SsdemMaterial &b);

struct SsdemMaterialFile {
  std::string units;    // a LAMMPS unit style: the first line's UNITS: tag, or a 'units' line
  std::string date;     // the first line's DATE: tag, "" if none
  double stiffness_factor = 1.0;    // brings kn, kt to the run's units (set by the reader)
  std::map<std::string, SsdemMaterialSpec> materials;    // unfinished: overrides may follow
};

// Reads a material file for a run in unit style `run_units` (LAMMPS's `units`). Its units come
// from the first line's UNITS: tag, as in LAMMPS potential files
// ("# DATE: 2026-12-20 UNITS: si CONTRIBUTOR: ..."), or from a 'units STYLE' line; when they
// differ from run_units, kn and kt are converted where stiffness_unit_factor knows how (si and
// cgs), and otherwise reading fails. On failure returns false with `error` naming the file, the
// line and what to do.
bool read_material_file(const std::string &path, const std::string &run_units,
                        SsdemMaterialFile &out, std::string &error);

// Factor that converts a stiffness (force/distance) from one LAMMPS unit style to another;
// 0 when no conversion is known.
double stiffness_unit_factor(const std::string &from, const std::string &to);

}    // namespace pkddem

#endif
