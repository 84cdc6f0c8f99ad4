// pkddem: direct sums the gravity tree and its Ewald correction are checked against (unit
// tests, benches). Engine-free.
#ifndef PKDDEM_CORE_GRAVITY_REFERENCE_H
#define PKDDEM_CORE_GRAVITY_REFERENCE_H

#include "gravity_types.h"

namespace pkddem {

// Exact O(N^2) sum with the tree's softening (non-periodic). Adds into acc and pot (per unit
// mass); eps: per-particle softening lengths or nullptr (then options.eps).
void gravity_direct_sum(const GravityOptions &options, int n, const double *x, const double *m,
                        const double *eps, double *acc, double *pot);

// Independent O(N^2) reference: plain Ewald sums of point masses (real-space images of
// erfc(alpha r)/r and reciprocal structure factors, with the background and each particle's
// own images), Newtonian, for options.box_*. Adds into acc and pot (per unit mass).
void gravity_ewald_direct(const GravityOptions &options, int n, const double *x, const double *m,
                          double *acc, double *pot);

}    // namespace pkddem

#endif
