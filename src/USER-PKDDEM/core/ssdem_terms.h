// pkddem: the soft-sphere contact law of Schwartz, Richardson & Michel (2012), "S12", as its
// terms: the normal spring and dashpot, the tangential spring, rolling friction and twisting
// friction. Each term is a small struct that declares its material values (with their
// keywords), the per-type-pair parameters it derives from them, what it reads of a contact's
// frame, when a scene needs it, and its share of the force (its kernel). The material, the
// parameters, the keyword registry and the compiled variants of the law are all made from the
// list of terms, SsdemLawTerms, at compile time: a variant is a type (SsdemLaw) that the
// contact loops are templates on, so a term a scene does not need costs nothing, and no call is
// made per contact. docs/design.md, "Adding a contact term". Engine-free.
#ifndef PKDDEM_CORE_SSDEM_TERMS_H
#define PKDDEM_CORE_SSDEM_TERMS_H

#include "ssdem_types.h"

#include <iterator>
#include <limits>
#include <type_traits>
#include <utility>

namespace pkddem {

// What a term reads of a contact's frame (SsdemFrame) beyond the normal, the overlap and the
// lever arms, and whether it needs the contact's memory kept from step to step.
struct SsdemNeeds {
  bool predicted = false;    // u_pred and the reduced mass: velocities at the force's time
  bool drift = false;        // u_drift: the half-step velocities
  bool twist_rate = false;   // the pair's mean spin about the normal
  bool roll = false;         // roll_spin, roll_arm
  bool twist = false;        // twist_spin, contact_radius_sq
  bool history = false;      // the contact's memory (SsdemHistory): its age at least
  constexpr SsdemNeeds operator|(const SsdemNeeds &o) const
  {
    return {predicted || o.predicted, drift || o.drift, twist_rate || o.twist_rate,
            roll || o.roll, twist || o.twist, history || o.history};
  }
};

// A material keyword of pair_coeff ssdem, material files (potentials/) and wall files: its
// name, pkdgrav's name for it in wall files (or nullptr), its place in the documented list
// (which is also the order of the values in the pair's restart records), the rule its value
// obeys, and the member of the term's Material it sets (a flag: no value, sets `flag`).
enum class SsdemValueRule { Positive, NonNegative, Restitution, Flag };
template <class Material> struct SsdemTermKeyword {
  const char *name;
  const char *pkdgrav;
  int order;
  SsdemValueRule rule;
  double Material::*value;
  bool Material::*flag;
};

// Which terms a variant of the law computes, chosen at run time from the scene's materials
// (SsdemTerms::include); each term sets its own flags. A variant leaves a term out entirely
// (no work, no branch) when no type pair of the scene needs it.
struct SsdemTerms {
  bool damping = false;      // en < 1 or et < 1: the dashpots
  bool friction = false;     // mus > 0: tangential spring, dashpot and Coulomb limit
  bool rolling = false;      // mur > 0
  bool twisting = false;     // mut > 0
  bool limit_damping = false;    // limit_damping and en < 1: the normal force clamped at 0
  bool history() const { return friction || rolling || twisting; }
  // the velocities predicted at the force's time (the dashpots, rolling and twisting)
  bool rates() const { return damping || rolling || twisting; }
  // (limit_damping counts only with damping: without a dashpot the force is never attractive)
  int index() const
  {
    return damping | friction << 1 | rolling << 2 | twisting << 3 | (damping & limit_damping) << 4;
  }
  static SsdemTerms from_index(int index)    // the inverse of index()
  {
    SsdemTerms t;
    t.damping = index & 1;
    t.friction = index & 2;
    t.rolling = index & 4;
    t.twisting = index & 8;
    t.limit_damping = (index & 16) && t.damping;
    return t;
  }
  static constexpr int kVariants = 32;    // index() < kVariants
  // adds the terms that material m needs (the material of one type pair, or of a wall)
  template <class Material> void include(const Material &m);
};

// A compiled variant of the law: the terms of SsdemTerms::index() == Index.
template <int Index> struct SsdemLaw {
  static constexpr int index = Index;
  static constexpr bool damping = (Index & 1) != 0;
  static constexpr bool friction = (Index & 2) != 0;
  static constexpr bool rolling = (Index & 4) != 0;
  static constexpr bool twisting = (Index & 8) != 0;
  static constexpr bool limit_damping = damping && (Index & 16) != 0;
  static constexpr SsdemTerms terms() { return SsdemTerms::from_index(Index); }
};

// The variant of index I, one type for the indices that name the same terms (the clamp's bit
// counts only with damping).
template <int I> using SsdemLawOf = SsdemLaw<(I & 1) ? I : (I & 15)>;

// What the terms of one contact hand on to each other, in the order the law runs them.
struct SsdemLawState {
  double un_pred, un_drift;    // normal parts of u_pred and u_drift
  Vec3 ut_pred;                // tangential part of u_pred
  double sqrt_mu;              // of the pair's reduced mass (0 where no term needs rates)
  double dashpot_weight;       // the share of the step in contact (the dashpots' impulse)
  double fn, fn_abs;           // normal force, repulsive positive
  Vec3 ft;                     // tangential force on p
  Vec3 torque_p, torque_n;
  double energy;               // elastic energy in the springs
};

// A term's hooks that it does not need.
struct SsdemTermBase {
  template <class Law, class Params>
  static PKDDEM_HOT_INLINE void force(const Params &, const SsdemFrame &, SsdemHistory &, double,
                                      bool, SsdemLawState &)
  {
  }
  template <class Law, class Params>
  static PKDDEM_HOT_INLINE void torque(const Params &, const SsdemFrame &, const SsdemHistory &,
                                       SsdemLawState &)
  {
  }
};

/* ----------------------------------------------------------------------
   the terms; their hooks run in the order of SsdemLawTerms: force() of each, then the
   contact's memory advances (normal, age, reduced mass), then torque() of each
------------------------------------------------------------------------- */

// The normal spring and dashpot, always on; damping (en < 1 or et < 1: both dashpots) and
// limit_damping (the normal force kept from turning attractive, F_N = max(0, F_N), as LAMMPS's
// pair granular limit_damping: off, the dashpot pulls the surfaces together just before they
// part when en < 1, S12's law and pkdgrav's) are its options.
struct SsdemNormalTerm : SsdemTermBase {
  struct Material {
    double kn = 0.0;    // normal spring constant (force/distance)
    double en = 1.0;    // normal coefficient of restitution, in (0,1]
    bool limit_damping = false;
  };
  static constexpr SsdemTermKeyword<Material> keywords[] = {
      {"kn", "k_n", 0, SsdemValueRule::Positive, &Material::kn, nullptr},
      {"en", "epsn", 2, SsdemValueRule::Restitution, &Material::en, nullptr},
      {"limit_damping", nullptr, 7, SsdemValueRule::Flag, nullptr, &Material::limit_damping}};
  // dashpot C = cn_factor sqrt(mu), contact time tau = tau_factor sqrt(mu); fn_min: the least
  // normal force, 0 with limit_damping, else -inf (a clamp that never acts, read only by the
  // variants with limit_damping, where some type pair has it)
  struct Params {
    double kn = 0.0, cn_factor = 0.0, tau_factor = 0.0;
    double fn_min = -std::numeric_limits<double>::infinity();
    static constexpr int size = 4;
    static PKDDEM_HOT_INLINE Params load(const double *t, int at)
    {
      return {t[at], t[at + 1], t[at + 2], t[at + 3]};
    }
  };
  static Params params(const Material &m)
  {
    return {m.kn, 2.0 * damping_ratio(m.en) * std::sqrt(m.kn), contact_time(m.kn, m.en, 1.0),
            m.limit_damping ? 0.0 : -std::numeric_limits<double>::infinity()};
  }
  static void enable(const Material &m, SsdemTerms &t)
  {
    t.damping |= m.en < 1.0;
    t.limit_damping |= m.limit_damping && m.en < 1.0;
  }
  template <class Law> static constexpr SsdemNeeds needs()
  {
    SsdemNeeds n;
    n.predicted = n.drift = Law::damping;
    return n;
  }

  template <class Law, class P>
  static PKDDEM_HOT_INLINE void force(const P &c, const SsdemFrame &f, SsdemHistory &, double dt,
                                      bool, SsdemLawState &s)
  {
    const double overlap = f.overlap;
    // The dashpot force jumps where a contact begins and ends: its impulse over the step must
    // count only the time in contact, or the restitution is off by O(zeta h / tau) (2% at
    // h = tau/50 for en = 0.5) depending on where in a step the surfaces meet. The kick of this
    // force covers [t - h/2, t + h/2]; at the first step of a contact it covers instead the
    // time since the surfaces met (x / |u_n| over the last drift, whose velocity is v), at the
    // last one the time until they part (over the next drift, whose velocity is extrapolated).
    // Written without branches (selects only), so that a loop over many contacts vectorises:
    // the unused side of each select may divide by zero, its inf or NaN discarded.
    s.dashpot_weight = 1.0;
    if constexpr (Law::damping) {
      const double approach = -s.un_drift * dt;                        // over the last drift
      const double recession = (2.0 * s.un_pred - s.un_drift) * dt;    // over the next one
      const double since_met = select(approach > overlap, overlap / approach, 0.5);
      const double until_parted = select(recession > overlap, overlap / recession, 0.5);
      s.dashpot_weight = since_met + until_parted;
    }
    double fn = c.kn * overlap;
    if constexpr (Law::damping) fn -= s.dashpot_weight * c.cn_factor * s.sqrt_mu * s.un_pred;
    // Without the clamp the dashpot turns the force attractive near the contact's end (for the
    // last 2 asin(zeta)/pi of it, down to C_n u_n at parting: docs/accuracy.md), and friction,
    // rolling and twisting then act with |F_N|, as in pkdgrav; with it, with F_N = max(0, F_N).
    if constexpr (Law::limit_damping) fn = select(fn < c.fn_min, c.fn_min, fn);
    s.fn = fn;
    s.fn_abs = std::fabs(fn);
    s.energy = 0.5 * c.kn * overlap * overlap;
  }
};

// The tangential spring S with its dashpot and Coulomb limit (mus > 0).
struct SsdemTangentialTerm : SsdemTermBase {
  struct Material {
    double kt = 0.0;     // tangential spring constant (force/distance)
    double et = 1.0;     // tangential coefficient of restitution, in (0,1]
    double mus = 0.0;    // static friction coefficient
  };
  static constexpr SsdemTermKeyword<Material> keywords[] = {
      {"kt", "k_t", 1, SsdemValueRule::NonNegative, &Material::kt, nullptr},
      {"et", "epst", 3, SsdemValueRule::Restitution, &Material::et, nullptr},
      {"mus", "mu_s", 4, SsdemValueRule::NonNegative, &Material::mus, nullptr}};
  // kt_inv: 1/kt, or 0 for kt = 0 (no spring to keep)
  struct Params {
    double kt = 0.0, ct_factor = 0.0, kt_inv = 0.0, mus = 0.0;
    static constexpr int size = 4;
    static PKDDEM_HOT_INLINE Params load(const double *t, int at)
    {
      return {t[at], t[at + 1], t[at + 2], t[at + 3]};
    }
  };
  static Params params(const Material &m)
  {
    return {m.kt, 2.0 * damping_ratio(m.et) * std::sqrt(m.kt), m.kt > 0.0 ? 1.0 / m.kt : 0.0,
            m.mus};
  }
  static void enable(const Material &m, SsdemTerms &t)
  {
    t.damping |= m.et < 1.0;
    t.friction |= m.mus > 0.0;
  }
  template <class Law> static constexpr SsdemNeeds needs()
  {
    SsdemNeeds n;
    n.drift = n.twist_rate = n.history = Law::friction;
    return n;
  }

  template <class Law, class P>
  static PKDDEM_HOT_INLINE void force(const P &c, const SsdemFrame &f, SsdemHistory &history,
                                      double dt, bool update_history, SsdemLawState &s)
  {
    if constexpr (Law::friction) {
      const Vec3 &nhat = f.normal;
      Vec3 spring = history.spring;
      if (update_history) {
        // S12's two stages: turn S with the pair's mean spin about the normal, then with the
        // normal itself from its last direction to the new one (a new contact has neither)
        const Vec3 turned = rotate_by_then_between(spring, (dt * f.twist_rate) * history.normal,
                                                   history.normal, nhat);
        spring = select(is_zero(history.normal), spring, turned);
        spring += dt * (f.u_drift - s.un_drift * nhat);
      }
      Vec3 ft = c.kt * spring;
      if constexpr (Law::damping) ft += (s.dashpot_weight * c.ct_factor * s.sqrt_mu) * s.ut_pred;
      const double ft_max = c.mus * s.fn_abs;
      const double ft_sq = norm2(ft);
      const double s_sq = norm2(spring);
      // (a force evaluated without advancing the history repeats the last one's slip)
      const bool slip = (ft_sq > ft_max * ft_max) |
          (!update_history & (history.slipping != 0.0) & (s_sq != 0.0));
      if (update_history) history.slipping = select(slip, 1.0, 0.0);
      // slip: the force sits on the Coulomb limit along S (along u_t for an empty spring)
      const bool along_spring = s_sq > 0.0;
      const Vec3 axis = select(along_spring, spring, ft);
      const double to_limit = ft_max / std::sqrt(select(along_spring, s_sq, ft_sq));
      ft = select(slip, to_limit * axis, ft);
      spring = select(slip, (to_limit * c.kt_inv) * axis, spring);
      if (update_history) history.spring = spring;
      s.energy += 0.5 * c.kt * norm2(spring);
      s.ft = ft;
      const Vec3 arm = cross(nhat, ft);
      s.torque_p = f.lever_p * arm;
      s.torque_n = f.lever_n * arm;
    }
  }
};

// Whether a contact has lasted one contact time: bouncing contacts, younger, feel no rolling or
// twisting friction.
template <class P>
PKDDEM_HOT_INLINE bool ssdem_settled(const P &c, const SsdemHistory &history,
                                     const SsdemLawState &s)
{
  return history.age >= c.tau_factor * s.sqrt_mu;
}

// Rolling friction (mur > 0), S12's.
struct SsdemRollingTerm : SsdemTermBase {
  struct Material {
    double mur = 0.0;    // rolling friction coefficient
  };
  static constexpr SsdemTermKeyword<Material> keywords[] = {
      {"mur", "mu_r", 5, SsdemValueRule::NonNegative, &Material::mur, nullptr}};
  struct Params {
    double mur = 0.0;
    static constexpr int size = 1;
    static PKDDEM_HOT_INLINE Params load(const double *t, int at) { return {t[at]}; }
  };
  static Params params(const Material &m) { return {m.mur}; }
  static void enable(const Material &m, SsdemTerms &t) { t.rolling |= m.mur > 0.0; }
  template <class Law> static constexpr SsdemNeeds needs()
  {
    SsdemNeeds n;
    n.predicted = n.roll = n.history = Law::rolling;
    return n;
  }

  template <class Law, class P>
  static PKDDEM_HOT_INLINE void torque(const P &c, const SsdemFrame &f,
                                       const SsdemHistory &history, SsdemLawState &s)
  {
    if constexpr (Law::rolling) {
      // S12: v_rot = l_p (w_p x n) - l_n (w_n x n) = w' x n with w' = l_p w_p - l_n w_n, and
      // the torque's direction (v_rot x n) / |v_rot| is -w'_perp / |w'_perp|, w'_perp the
      // part of w' normal to n: no cross product needed. One lever arm (the reduced radius)
      // for both spheres, so the couple conserves spin.
      const Vec3 &nhat = f.normal;
      const Vec3 w_perp = f.roll_spin - dot(f.roll_spin, nhat) * nhat;
      const double w_perp_len = std::sqrt(norm2(w_perp));
      const double scale = -c.mur * s.fn_abs * f.roll_arm / w_perp_len;
      const bool settled = ssdem_settled(c, history, s);
      const Vec3 m = select(settled & (w_perp_len > 0.0), scale * w_perp, Vec3());
      s.torque_p += m;
      s.torque_n -= m;
    }
  }
};

// Twisting friction (mut > 0), S12's.
struct SsdemTwistingTerm : SsdemTermBase {
  struct Material {
    double mut = 0.0;    // twisting friction coefficient
  };
  static constexpr SsdemTermKeyword<Material> keywords[] = {
      {"mut", "mu_t", 6, SsdemValueRule::NonNegative, &Material::mut, nullptr}};
  struct Params {
    double mut = 0.0;
    static constexpr int size = 1;
    static PKDDEM_HOT_INLINE Params load(const double *t, int at) { return {t[at]}; }
  };
  static Params params(const Material &m) { return {m.mut}; }
  static void enable(const Material &m, SsdemTerms &t) { t.twisting |= m.mut > 0.0; }
  template <class Law> static constexpr SsdemNeeds needs()
  {
    SsdemNeeds n;
    n.predicted = n.twist = n.history = Law::twisting;
    return n;
  }

  template <class Law, class P>
  static PKDDEM_HOT_INLINE void torque(const P &c, const SsdemFrame &f,
                                       const SsdemHistory &history, SsdemLawState &s)
  {
    if constexpr (Law::twisting) {
      const double rc = std::sqrt(select(f.contact_radius_sq > 0.0, f.contact_radius_sq, 0.0));
      const double magnitude = std::copysign(c.mut * s.fn_abs * rc, f.twist_spin);
      const bool settled = ssdem_settled(c, history, s);
      const Vec3 m = select(settled & (f.twist_spin != 0.0), magnitude * f.normal, Vec3());
      s.torque_p += m;
      s.torque_n -= m;
    }
  }
};

/* ----------------------------------------------------------------------
   the list of terms, and what is made from it
------------------------------------------------------------------------- */

template <class... Terms> struct SsdemTermList {
  // every term's material values, and its parameters: one struct each, the terms' in order
  struct Material : Terms::Material... {};
  struct Params : Terms::Params... {};
  static constexpr int kParamsSize = (Terms::Params::size + ... + 0);
  // how many of the terms' keywords take a value, and how many are flags
  template <class Term> static constexpr int flags_of()
  {
    int n = 0;
    for (const auto &k : Term::keywords) n += k.flag != nullptr;
    return n;
  }
  static constexpr int kFlags = (flags_of<Terms>() + ... + 0);
  static constexpr int kValues = (static_cast<int>(std::size(Terms::keywords)) + ... + 0) - kFlags;

  template <class F> static void each(F &&f) { (f(static_cast<Terms *>(nullptr)), ...); }
  template <class Law> static constexpr SsdemNeeds needs()
  {
    return (Terms::template needs<Law>() | ... | SsdemNeeds());
  }
  template <class Law, class P>
  static PKDDEM_HOT_INLINE void force(const P &c, const SsdemFrame &f, SsdemHistory &h,
                                      double dt, bool update, SsdemLawState &s)
  {
    (Terms::template force<Law>(c, f, h, dt, update, s), ...);
  }
  template <class Law, class P>
  static PKDDEM_HOT_INLINE void torque(const P &c, const SsdemFrame &f, const SsdemHistory &h,
                                       SsdemLawState &s)
  {
    (Terms::template torque<Law>(c, f, h, s), ...);
  }
  // the parameters at `at` of a flat table of them (kParamsSize doubles a type pair), each
  // read by index: the form a vectorised loop turns into gathers
  template <class P> static PKDDEM_HOT_INLINE P load(const double *table, int at)
  {
    P c;
    int offset = at;
    ((static_cast<typename Terms::Params &>(c) = Terms::Params::load(table, offset),
      offset += Terms::Params::size),
     ...);
    return c;
  }
};

using SsdemLawTerms =
    SsdemTermList<SsdemNormalTerm, SsdemTangentialTerm, SsdemRollingTerm, SsdemTwistingTerm>;

// What a user specifies for a pair of materials: the terms' values (kn, en, limit_damping;
// kt, et, mus; mur; mut).
struct SsdemMaterial : SsdemLawTerms::Material {};

// Per type pair, everything that does not depend on the two particles, precomputed once.
struct SsdemParams : SsdemLawTerms::Params {
  static constexpr int kSize = SsdemLawTerms::kParamsSize;    // doubles
  SsdemParams() = default;
  explicit SsdemParams(const SsdemMaterial &m)
  {
    SsdemLawTerms::each([&](auto *term) {
      using Term = std::remove_pointer_t<decltype(term)>;
      static_cast<typename Term::Params &>(*this) = Term::params(m);
    });
  }
};

template <class Material> void SsdemTerms::include(const Material &m)
{
  SsdemLawTerms::each([&](auto *term) {
    using Term = std::remove_pointer_t<decltype(term)>;
    Term::enable(m, *this);
  });
}

template <class F, int... I>
PKDDEM_HOT_INLINE void ssdem_dispatch_of(int index, F &&f, std::integer_sequence<int, I...>)
{
  ((index == I ? (f(std::integral_constant<int, I>()), 0) : 0), ...);
}

// Calls f(std::integral_constant<int, I>()) for the I in [0, N) that equals index: the one
// dispatch from a choice made at run time (a variant of the law, a flag) to compiled code.
template <int N, class F> PKDDEM_HOT_INLINE void ssdem_dispatch(int index, F &&f)
{
  ssdem_dispatch_of(index, f, std::make_integer_sequence<int, N>());
}

}    // namespace pkddem

#endif
