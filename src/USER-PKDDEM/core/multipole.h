// pkddem: Cartesian multipole moments of point masses about a centre, to hexadecapole (order 4),
// for the gravity tree. Engine-free.
//
// Layout (kMultipoleSize = 35 doubles): the raw moments M_abc = sum_k m_k dx^a dy^b dz^c of the
// offsets d_k = x_k - centre, by degree n = a + b + c (offsets 0, 1, 4, 10, 20), and within a
// degree by a descending, then b descending:
//   [0] m | [1..3] x y z | [4..9] xx xy xz yy yz zz | [10..19] xxx xxy xxz xyy xyz xzz yyy yyz
//   yzz zzz | [20..34] xxxx xxxy xxxz xxyy xxyz xxzz xyyy xyyz xyzz xzzz yyyy yyyz yyzz yzzz zzzz
// Raw (not traceless) moments are additive about a common centre and shift exactly, so cells
// combine children and ranks sum their totals. For evaluation they are turned once per cell into
// a "field": the coefficients of the harmonic polynomials s_n(r) = T_n . r^n (T_n the traceless
// part of the degree-n moment) scaled by (2n-1)!!/n!, so that the potential of the expansion at
// r = target - centre is
//   phi(r) = -G sum_n s_n(r) / |r|^(2n+1)       (exact Taylor series of -G sum m / |r - d|)
// and the acceleration is -grad phi. The dipole (n = 1) vanishes about the centre of mass.
#ifndef PKDDEM_CORE_MULTIPOLE_H
#define PKDDEM_CORE_MULTIPOLE_H

#include "vec3.h"

namespace pkddem {

constexpr int kMultipoleMaxOrder = 4;
constexpr int kMultipoleSize = 35;

// Number of moments of orders 0..order: 1, 4, 10, 20, 35.
constexpr int multipole_size(int order) { return (order + 1) * (order + 2) * (order + 3) / 6; }
// First index of degree n in the layout.
constexpr int multipole_offset(int n) { return n * (n + 1) * (n + 2) / 6; }

// Exponents (a, b, c) of layout index i.
struct Monomial {
  int a, b, c;
};
Monomial multipole_monomial(int i);
// Layout index of x^a y^b z^c (a + b + c <= 4).
int multipole_index(int a, int b, int c);

// mom[0..size) += mass * d^alpha for orders 0..order (d = position - centre).
void multipole_add_point(double *mom, int order, const Vec3 &d, double mass);

// out += the moments `mom` (about an old centre) re-expressed about a new centre, where
// shift = old centre - new centre. Exact (binomial expansion of (d + shift)^alpha).
void multipole_shift_add(const double *mom, int order, const Vec3 &shift, double *out);

// The field coefficients (see above) of moments `mom`, orders 0..order, written to field[0..35)
// (entries above `order` are zeroed).
void multipole_field(const double *mom, int order, double *field);

// Adds the potential (per unit G: -sum s_n / r^(2n+1)) and acceleration (per unit G) of a field
// at r = target - centre. r must be outside the sources' ball (no softening here).
void multipole_evaluate(const double *field, int order, const Vec3 &r, double &pot, Vec3 &acc);

// For a general radial kernel g(|y|) (the Ewald correction): the expansion
//   sum_alpha (-1)^|alpha| / alpha! M_alpha d^alpha g(|y|) = sum_{m=0..order} Q_m(y) g_m(r),
// g_m = (1/r d/dr)^m g, where Q_m are polynomials of degree <= m built from the raw moments.
// radial_q writes them as full 35-coefficient polynomials (coefficient of monomial i of y)
// into q[m * 35 + i], m = 0..4.
void multipole_radial_q(const double *mom, int order, double *q);
// Value and gradient of a 35-coefficient polynomial at y.
double polynomial_value(const double *coeff, const Vec3 &y, Vec3 *grad);

}    // namespace pkddem

#endif
