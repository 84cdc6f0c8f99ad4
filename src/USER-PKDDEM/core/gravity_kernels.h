// pkddem: the gravity tree's interaction kernels and the lists they read: softened
// particle-particle sums (double, and single precision at theta > 0), the particle-cell
// multipole sum, and the far cells' local expansions. Used by the walk (gravity_walk.cpp) and
// the tree build (a cell's field in the kernels' float units). Engine-free.
//
// Precision: at theta > 0 particle-particle and cell-particle terms are evaluated in single
// precision (as pkdgrav3 does), in scaled units as offsets from the group's centre, with
// double sums: ~1e-7 relative per term (2e-7 group size / separation for a particle pair), far
// below the multipole truncation error. theta = 0 (exact summation) evaluates its particle
// terms in double (1/sqrt from a float seed and a Newton step, relative error ~1e-14).
//
// Instruction sets: the kernels are built for x86-64-v4, x86-64-v3 and the baseline by GCC's
// function multiversioning, the version picked when the library is loaded (simd_kernel.h).
// The unit tests also run each version alone against the baseline
// (test_gravity_kernel_versions.cpp): the loader runs only the widest this CPU has.
#ifndef PKDDEM_CORE_GRAVITY_KERNELS_H
#define PKDDEM_CORE_GRAVITY_KERNELS_H

#include "gravity_types.h"

#include <cstddef>
#include <cstring>
#include <vector>

namespace pkddem {
namespace gravity {

// Spline kernel at r = 0: potential -(7/5) m / eps.
constexpr double kSplineSelf = 1.4;
// Targets per call of the float kernels (a group's, or a large leaf's in slices).
constexpr int kMaxTargets = 256;
// A group's targets are padded to a multiple of kLanes (copies of its first target, whose
// results are dropped). The c-list kernel runs over the cells and, for each, over the targets
// in fixed blocks of kLanes, so one cell's coefficients (and the constant multiples of them
// that the gradients need) are loaded once per group and the target loop vectorises without
// a remainder.
constexpr int kLanes = 16;

// The targets of one group, in double, with their sums.
struct Targets {
  int n = 0, padded = 0;
  std::vector<double> x, y, z, eps, ax, ay, az, pot;
  void resize(int size)
  {
    for (auto *v : {&x, &y, &z, &eps, &ax, &ay, &az, &pot}) v->assign(size, 0.0);
  }
};

// A p-list.
struct Sources {
  std::vector<double> x, y, z, m, eps;
  void clear()
  {
    for (auto *v : {&x, &y, &z, &m, &eps}) v->clear();
  }
  void add(double xs, double ys, double zs, double ms, double es)
  {
    x.push_back(xs);
    y.push_back(ys);
    z.push_back(zs);
    m.push_back(ms);
    eps.push_back(es);
  }
  // count consecutive particles, positions moved by (dx, dy, dz)
  void add_range(int count, const double *xs, const double *ys, const double *zs,
                 const double *ms, const double *es, double dx, double dy, double dz)
  {
    const size_t at = x.size();
    for (auto *v : {&x, &y, &z, &m, &eps}) v->resize(at + count);
    double *__restrict ox = x.data() + at, *__restrict oy = y.data() + at,
                       *__restrict oz = z.data() + at;
    for (int k = 0; k < count; k++) {
      ox[k] = xs[k] + dx;
      oy[k] = ys[k] + dy;
      oz[k] = zs[k] + dz;
    }
    std::memcpy(m.data() + at, ms, sizeof(double) * count);
    std::memcpy(eps.data() + at, es, sizeof(double) * count);
  }
  int size() const { return static_cast<int>(x.size()); }
};

// Cells of an interaction list: centres of mass and each one's coefficients (the float field
// of the cell kernel, or the folded moments of local_expansion.h).
template <class Coefficient>
struct CellList {
  std::vector<double> x, y, z;
  std::vector<const Coefficient *> coefficients;
  void clear()
  {
    x.clear();
    y.clear();
    z.clear();
    coefficients.clear();
  }
  void add(double cx, double cy, double cz, const Coefficient *c)
  {
    x.push_back(cx);
    y.push_back(cy);
    z.push_back(cz);
    coefficients.push_back(c);
  }
  int size() const { return static_cast<int>(x.size()); }
};
using Cells = CellList<float>;       // evaluated at each target
using FarCells = CellList<double>;   // through one local expansion for the targets

// Cell-particle terms are evaluated in single precision (twice the lanes of double), in
// scaled units: lengths times the tree's power of two sL ~ 1 / (tree size), masses times
// sM ~ 1 / (total mass), so float's range always suffices; offsets from the group's centre,
// so the separation keeps float's relative precision. The fields are stored that way
// (35 floats per cell, float_field). Measured: the float arithmetic changes forces by ~1e-7
// relative rms, far below the multipole truncation error (1e-6 .. 1e-2 for theta 0.3 .. 1).
struct FloatTargets {
  float x[kMaxTargets], y[kMaxTargets], z[kMaxTargets], e[kMaxTargets];
  float ax[kMaxTargets], ay[kMaxTargets], az[kMaxTargets], pot[kMaxTargets];
};

// Scales of the single-precision kernels (see FloatTargets).
struct FloatUnits {
  double sl = 1.0, sm = 1.0;    // powers of two: length and mass factors
  double acc() const { return sl * sl / sm; }
  double pot() const { return sl / sm; }
};

// The p-list in single precision for the float particle kernel, in the float units, as offsets
// from the group's centre, padded to a multiple of 8 with massless sources far away.
struct FloatSources {
  std::vector<float> x, y, z, m, e;
  int padded = 0;
  void assign(const Sources &s, const double *centre, const FloatUnits &u);
};

// The p-list s on the targets t in double (theta = 0); sl: the tree's length unit (the seed of
// the refined 1/sqrt is taken in it).
void run_pp(GravitySoftening softening, Targets &t, const Sources &s, double sl);
// The p-list s on the targets t in the float units u, offsets from centre (theta > 0).
void run_pp_float(GravitySoftening softening, Targets &t, FloatTargets &ft, FloatSources &fs,
                  const Sources &s, const double *centre, const FloatUnits &u);
// The c-list c on the targets t (t.n of them, padded to t.padded, a multiple of kLanes).
void run_pc(const GravityOptions &opt, Targets &t, FloatTargets &ft, const Cells &c,
            const double *centre, const FloatUnits &u);
// full[0..kLocalSize) += the local expansion about centre of the far cells
void add_far_expansions(const FarCells &far, int order, const double *centre, double *full);
// A cell's field (multipole_field) in the float kernel's units.
void float_field(const double *field, const FloatUnits &u, float *out);

}    // namespace gravity
}    // namespace pkddem

#endif
