// pkddem: Ewald summation for the periodic gravity tree (Hernquist, Bouchet & Suto 1991, as
// pkdgrav does). Engine-free.
//
// The periodic potential of a source j at a target i is G m_j psi(x_i - x_j), psi the Ewald sum
// of 1/r over all images with a neutralising uniform background (psi averages to zero over the
// box). Split psi = S + chi, S(y) = sum over the 27 nearest image offsets n of 1/|y - n L|: the
// tree walks S (the box and its 26 neighbours, a target's own images included), and chi, which
// is smooth wherever targets and sources are both in the box, is summed for all sources at once
// by Taylor-expanding sum_j m_j chi(x - c - d_j) about the box centre c to the hexadecapole,
// using the whole box's raw moments about c. chi itself is evaluated as an Ewald sum: real-space
// images of erfc(alpha r)/r (with 1/r removed for the 27 near offsets, i.e. -erf(alpha r)/r
// there), reciprocal-space terms, and the background constant -pi / (alpha^2 V).
//
// Error: exact up to the truncation of that Taylor series (moments of order >= 5 are dropped).
// Its ratio of convergence is the box's particle radius (up to sqrt 3 / 2 L) over the distance
// to chi's nearest singularity (an image two boxes away, at least 1.5 L), so even a perfect
// lattice keeps a small residual force unless its distribution has no moments above order 4
// (see test_gravity_ewald.cpp for measured sizes).
#ifndef PKDDEM_CORE_GRAVITY_EWALD_H
#define PKDDEM_CORE_GRAVITY_EWALD_H

#include "gravity_types.h"

#include <vector>

namespace pkddem {

class EwaldCorrection {
 public:
  // box_moments: the whole periodic system's raw moments about the box centre (its center
  // must be the box centre).
  EwaldCorrection(const GravityOptions &options, const GravityCellRecord &box_moments);
  // Adds G * (the chi part) to pot (per unit mass) and acc at position x (inside the box).
  void add(const Vec3 &x, double &pot, Vec3 &acc) const;

 private:
  struct Image {
    Vec3 offset;
    bool near;    // one of the 27 that the tree walks: kernel -erf(alpha r)/r
  };
  struct Wave {
    Vec3 k;
    double re, im;    // 2 A_k * (truncated sum_j m_j exp(-i k.d_j)); the factor 2 for -k
  };
  double G_, alpha_, background_;
  Vec3 center_{};
  double q_[5 * 35];    // multipole_radial_q of the moments
  std::vector<Image> images_;
  std::vector<Wave> waves_;
};

}    // namespace pkddem

#endif
