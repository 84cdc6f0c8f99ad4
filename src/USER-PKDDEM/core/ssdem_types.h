// pkddem: the state the soft-sphere contact law (ssdem_contact.h) works on: the two bodies,
// a contact's memory, its frame and its result. Engine-free.
#ifndef PKDDEM_CORE_SSDEM_TYPES_H
#define PKDDEM_CORE_SSDEM_TYPES_H

#include "vec3.h"

#include <cmath>
#include <cstddef>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>

namespace pkddem {

// Always inlined into its contact loop: called out of line, its results would go through
// memory and back (a store-forwarding stall per contact). PKDDEM_HOT_LAMBDA: the same for a
// lambda, `[](...) PKDDEM_HOT_LAMBDA { ... }`.
#if defined(__GNUC__)
#define PKDDEM_HOT_INLINE inline __attribute__((always_inline))
#define PKDDEM_HOT_LAMBDA __attribute__((always_inline))
#else
#define PKDDEM_HOT_INLINE inline
#define PKDDEM_HOT_LAMBDA
#endif

// Damping ratio zeta of a linear spring-dashpot whose restitution is e: C = 2 zeta sqrt(k mu).
inline double damping_ratio(double e)
{
  const double ln_e = std::log(e);
  return -ln_e / std::sqrt(M_PI * M_PI + ln_e * ln_e);
}

// Duration of a contact of the damped linear oscillator (S12 eq. 39 with xi = zeta).
inline double contact_time(double kn, double en, double reduced_mass)
{
  const double zeta = damping_ratio(en);
  return M_PI * std::sqrt(reduced_mass / kn) / std::sqrt(1.0 - zeta * zeta);
}

// The reduced mass of a pair (symmetric in its arguments, bit for bit).
inline double reduced_mass(double m1, double m2) { return m1 * m2 / (m1 + m2); }

// v, omega: the leapfrog's half-step velocities, which advance the tangential spring.
// v_pred, omega_pred: velocities predicted at the force's time (S12), which the dashpots and
// the rolling and twisting directions use; equal to v, omega where no prediction is made.
struct SsdemSphere {
  Vec3 x, v, omega, v_pred, omega_pred;
  double radius = 0.0, mass = 0.0;
};

/* ----------------------------------------------------------------------
   a contact's memory: its values, declared once (kSsdemHistoryValues), and what is made
   from them (SsdemHistory's size, pack and unpack, the block loop's lanes, a fresh slot)
------------------------------------------------------------------------- */

// The values a contact keeps from step to step, one member each (a double or a Vec3). A fresh
// slot holds zeros: normal == 0 means "no contact yet".
struct SsdemHistoryValues {
  Vec3 spring{};    // tangential spring S, in the tangent plane of `normal`
  Vec3 normal{};    // unit normal at the last update
  double age = 0.0;    // time in contact
  double sqrt_reduced_mass = 0.0;    // of the pair, kept from the contact's first step
  // 1 if the last update slid (its force sat on the Coulomb limit along S): an evaluation that
  // does not advance the history (a run's setup, single()) then repeats that force
  double slipping = 0.0;
};

// Which part of the law keeps a value up to date: the law itself for every variant with a
// history (ssdem_law, ssdem_contact.h: what several terms read), or one term (ssdem_terms.h).
enum class SsdemHistoryKeeper { Law, Tangential };

// One value of the history: its name, its member (whose type gives its width in doubles) and
// its keeper.
template <class T> struct SsdemHistoryValue {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, Vec3>,
                "a history value is a double or a Vec3");
  static constexpr int width = std::is_same_v<T, Vec3> ? 3 : 1;
  const char *name;
  T SsdemHistoryValues::*member;
  SsdemHistoryKeeper keeper;
};

template <class T>
constexpr SsdemHistoryValue<T> ssdem_history_value(const char *name, T SsdemHistoryValues::*member,
                                                   SsdemHistoryKeeper keeper)
{
  return {name, member, keeper};
}

// The history's values in the order they are packed: the order restart files and fix
// wall/pkd's per-atom records hold them, which old files keep. A new value goes at the end
// (and the records' readers need a format for the shorter, older records).
inline constexpr auto kSsdemHistoryValues = std::make_tuple(
    ssdem_history_value("spring", &SsdemHistoryValues::spring, SsdemHistoryKeeper::Tangential),
    ssdem_history_value("normal", &SsdemHistoryValues::normal, SsdemHistoryKeeper::Law),
    ssdem_history_value("age", &SsdemHistoryValues::age, SsdemHistoryKeeper::Law),
    ssdem_history_value("sqrt_reduced_mass", &SsdemHistoryValues::sqrt_reduced_mass,
                        SsdemHistoryKeeper::Law),
    ssdem_history_value("slipping", &SsdemHistoryValues::slipping,
                        SsdemHistoryKeeper::Tangential));

namespace ssdem_history_detail {
using Table = std::remove_const_t<decltype(kSsdemHistoryValues)>;
constexpr std::size_t kCount = std::tuple_size_v<Table>;
// where value I starts among the packed doubles
template <std::size_t I> constexpr int offset()
{
  if constexpr (I == 0)
    return 0;
  else
    return offset<I - 1>() + std::tuple_element_t<I - 1, Table>::width;
}
template <class F, std::size_t... I>
PKDDEM_HOT_INLINE void each(F &f, std::index_sequence<I...>)
{
  (f(std::integral_constant<std::size_t, I>()), ...);
}
}    // namespace ssdem_history_detail

// Calls f(i) for every value of the history, in order, i a std::integral_constant: the value is
// ssdem_history_value_at<i>, and starts at ssdem_history_offset<i> among the packed doubles.
template <class F> PKDDEM_HOT_INLINE void ssdem_history_each(F &&f)
{
  ssdem_history_detail::each(f, std::make_index_sequence<ssdem_history_detail::kCount>());
}
template <std::size_t I>
inline constexpr auto ssdem_history_value_at = std::get<I>(kSsdemHistoryValues);
template <std::size_t I>
inline constexpr int ssdem_history_offset = ssdem_history_detail::offset<I>();

// A contact's memory, as its values (SsdemHistoryValues) and their packed form: `size`
// doubles, in the order of kSsdemHistoryValues.
struct SsdemHistory : SsdemHistoryValues {
  static constexpr int size = ssdem_history_detail::offset<ssdem_history_detail::kCount>();

  // Writes the values to, or reads them from, the doubles slot(0) ... slot(size - 1) (slot
  // returns a reference to each): packed at a pointer, or a lane of the block loop's arrays.
  template <class Slot> PKDDEM_HOT_INLINE void write(Slot slot) const
  {
    ssdem_history_each([&](auto i) PKDDEM_HOT_LAMBDA {
      put(this->*ssdem_history_value_at<i>.member, slot, ssdem_history_offset<i>);
    });
  }
  template <class Slot> PKDDEM_HOT_INLINE void read(Slot slot)
  {
    ssdem_history_each([&](auto i) PKDDEM_HOT_LAMBDA {
      get(this->*ssdem_history_value_at<i>.member, slot, ssdem_history_offset<i>);
    });
  }

  void pack(double *buf) const
  {
    write([buf](int i) PKDDEM_HOT_LAMBDA -> double & { return buf[i]; });
  }
  // the values at buf[at], ... (indexed, not through a pointer to them: the form a vectorised
  // loop over contacts, ssdem_batch.cpp, turns into gathers)
  static PKDDEM_HOT_INLINE SsdemHistory unpack(const double *buf, int at = 0)
  {
    SsdemHistory h;
    // (the index widened first: buf[at + i] for a constant i then folds into a gather's
    // displacement, as when written out)
    const std::ptrdiff_t first = at;
    h.read([buf, first](int i) PKDDEM_HOT_LAMBDA -> const double & { return buf[first + i]; });
    return h;
  }
  // a fresh slot's values, packed at buf
  static void clear(double *buf) { SsdemHistory().pack(buf); }
  bool in_contact() const { return !is_zero(normal); }

 private:
  template <class Slot> static PKDDEM_HOT_INLINE void put(double v, Slot &slot, int at)
  {
    slot(at) = v;
  }
  template <class Slot> static PKDDEM_HOT_INLINE void put(const Vec3 &v, Slot &slot, int at)
  {
    slot(at) = v.x;
    slot(at + 1) = v.y;
    slot(at + 2) = v.z;
  }
  template <class Slot> static PKDDEM_HOT_INLINE void get(double &v, Slot &slot, int at)
  {
    v = slot(at);
  }
  template <class Slot> static PKDDEM_HOT_INLINE void get(Vec3 &v, Slot &slot, int at)
  {
    v = {slot(at), slot(at + 1), slot(at + 2)};
  }
};

// Written whole by an evaluation that returns true, and uninitialised before: a contact loop
// makes one per pair.
struct SsdemContact {
  Vec3 force;              // total force on p (on n: -force)
  Vec3 torque_p{}, torque_n{};
  Vec3 tangential_force;   // its tangential part, on p
  double normal_force;     // repulsive positive
  double overlap;
  double energy;           // elastic energy stored in the springs
};

// A contact as the force law sees it, whatever the two bodies are (two spheres, or a sphere and
// a wall). "p" is the sphere whose frame keeps the history; the other body is "n". Filled only
// as far as the variant's terms need (see the two builders below).
struct SsdemFrame {
  Vec3 normal;               // unit, from p towards n
  double overlap;
  double lever_p, lever_n;   // from each centre to the contact point (S12's l_p, l_n)
  double reduced_mass;       // m_p m_n / (m_p + m_n), used where the history has none yet
  Vec3 u_drift;              // n's surface velocity relative to p's, half-step velocities
  Vec3 u_pred;               // the same with the velocities predicted at the force's time
  double twist_rate;         // the pair's mean spin about the normal (the spring's twist)
  Vec3 roll_spin;            // l_p w_p - l_n w_n, predicted: S12's rolling direction
  double roll_arm;           // lever arm of rolling friction (the reduced radius)
  double twist_spin;         // (w_n - w_p).normal, predicted: the twisting direction
  double contact_radius_sq;  // of the circle of contact
};

}    // namespace pkddem

#endif
