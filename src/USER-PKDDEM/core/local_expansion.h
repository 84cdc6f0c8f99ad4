// pkddem: local (Taylor) expansions of far cells' potentials about a walk group's centre, for
// the gravity tree. Engine-free.
//
// A cell with raw moments Q_m about its centre of mass cm (multipole.h's layout) stands for
// sum_p m_p / |x - x_p|. About a centre c, with R = c - cm and x = c + y,
//   sum_p m_p / |x - x_p| = sum_n L_n y^n,   L_n = (1 / n!) sum_m D^(n+m)(1/r)(R) (-1)^|m| Q_m / m!
// (multi-index factorials), the derivatives of 1/r computed by Lindsay & Krasny's (2001)
// recurrence for its Taylor coefficients. Every moment enters exactly; truncating at |n| <= 4
// adds an error of relative size ~ (|y| / |R|)^5 to the cell's potential (~ 2 (|y| / |R|)^4 to
// its force), so the tree uses it only for cells far from the group. The group's targets then
// evaluate one polynomial instead of every far cell.
// 1/r is harmonic, so only the entries with a z exponent of 0 or 1 are independent: moments are
// folded into those once per cell (local_moments: 25 numbers, not 35) and expansions are
// summed in them (25 coefficients); local_expand restores the others from Laplace's equation.
// That halves the work per far cell.
// A full expansion (kLocalSize coefficients of y^n, multipole.h's layout) can be moved to
// another centre exactly (local_shift: it is a polynomial), so an expansion made for a large
// cell of targets serves every cell inside it.
#ifndef PKDDEM_CORE_LOCAL_EXPANSION_H
#define PKDDEM_CORE_LOCAL_EXPANSION_H

#include "multipole.h"

namespace pkddem {

constexpr int kLocalOrder = 4;
// Independent entries of degrees 0..4 (z exponent 0 or 1): 1 + 3 + 5 + 7 + 9.
constexpr int kLocalTerms = (kLocalOrder + 1) * (kLocalOrder + 1);
// All coefficients, degrees 0..4.
constexpr int kLocalSize = multipole_size(kLocalOrder);

// A cell's raw moments (orders 0..order) folded into the kLocalTerms numbers local_add_cells
// takes (with the signs and factorials of L_n's sum).
void local_moments(const double *raw, int order, double *folded);

// local[0..kLocalTerms) += the independent coefficients about centre of `count` cells, in
// derivative form n! L_n: centres of mass (cx, cy, cz) and their local_moments. Each R must be
// non-zero.
// Moments above `order` must be zero in folded (as local_moments leaves them); they are skipped.
void local_add_cells(int count, const double *cx, const double *cy, const double *cz,
                     const double *const *folded, int order, const double *centre,
                     double *local);

// full[0..kLocalSize) += the expansion whose independent coefficients local_add_cells summed.
void local_expand(const double *independent, double *full);

// out[0..kLocalSize) += the expansion `full` about a centre c, re-expressed about c + shift.
void local_shift(const double *full, const double *shift, double *out);

// For n targets at (x, y, z): the value V = sum_n L_n (target - centre)^n of a full expansion
// and its gradient: pot[i] -= V (if pot) and a[i] += grad V (the tree's units: G = 1, pot per
// unit mass).
void local_evaluate(const double *full, const double *centre, int n, const double *x,
                    const double *y, const double *z, double *ax, double *ay, double *az,
                    double *pot);

}    // namespace pkddem

#endif
