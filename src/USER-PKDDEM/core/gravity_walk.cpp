// pkddem: the gravity tree's evaluate (gravity_tree.h): the descent of the tree of targets
// with a checklist, the walk of each group, and its kernels' calls.
#include "gravity_tree.h"

#include "gravity_ewald.h"
#include "gravity_kernels.h"
#include "gravity_opening.h"
#include "local_expansion.h"
#include "multipole.h"
#include "simd_kernel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>

namespace pkddem {

using gravity::Cells;
using gravity::FarCells;
using gravity::FloatSources;
using gravity::FloatTargets;
using gravity::FloatUnits;
using gravity::Sources;
using gravity::Targets;
using gravity::Verdict;

// A walk group as the walk sees it: its box, largest softening, centre (the box's) and the
// squared distance from that centre beyond which an accepted cell goes on the far list.
struct GravityTree::WalkTarget {
  double lo[3], hi[3];
  double eps_max;
  double centre[3];
  double radius;    // half the box's diagonal
  double far2;
};

// A checklist entry: a cell of the local tree under one of its image shifts, or of the
// imported forest (whose cells the sender shifted).
struct GravityTree::Check {
  int node;                  // in nodes_ or in the imported forest
  unsigned shift : 24;       // image shift of a local cell (index in Descent::shifts; R < 128)
  GravityForest forest : 8;
};

struct GravityTree::Lists {
  Sources particles;
  Cells cells;
  FarCells far;
  std::vector<Check> work;    // the checklist entries sift and walk have still to judge
  // an accepted cell with centre of mass (cx, cy, cz): far, or evaluated at each target
  void add_cell(const WalkTarget &target, double cx, double cy, double cz, const float *field,
                const double *folded)
  {
    const double cm[3] = {cx, cy, cz};
    if (gravity::far_from(target.centre, target.far2, cm))
      far.add(cx, cy, cz, folded);
    else
      cells.add(cx, cy, cz, field);
  }
};

// The state of one evaluate: the imported forest, the lists, the targets, the checklists of
// the descent (one per depth; a deque, so deeper levels do not move shallower ones) and the
// counts.
struct GravityTree::Descent {
  Descent(const GravityImportedForest &imported, double *acc_out, double *pot_out,
          const FloatUnits &u, bool use_local, double ratio2)
      : in(imported), acc(acc_out), pot(pot_out), units(u), local_far(use_local),
        far_ratio2(ratio2)
  {
  }
  const GravityImportedForest &in;
  double *acc, *pot;
  FloatUnits units;
  bool local_far;
  double far_ratio2;
  std::vector<Vec3> shifts;
  Lists lists;
  Targets t;
  FloatTargets ft;
  FloatSources float_particles;
  std::deque<std::vector<Check>> kept;
  double pp = 0.0, pc = 0.0, far = 0.0;
};

GravityTree::WalkTarget GravityTree::walk_target(const GravityNode &nd, const Descent &d) const
{
  WalkTarget target;
  double half_diagonal2 = 0.0;
  for (int k = 0; k < 3; k++) {
    target.lo[k] = nd.lo[k];
    target.hi[k] = nd.hi[k];
    target.centre[k] = 0.5 * (nd.lo[k] + nd.hi[k]);
    half_diagonal2 += 0.25 * (nd.hi[k] - nd.lo[k]) * (nd.hi[k] - nd.lo[k]);
  }
  target.radius = std::sqrt(half_diagonal2);
  target.eps_max = nd.eps_max;
  target.far2 = d.local_far ? half_diagonal2 * d.far_ratio2
                              : std::numeric_limits<double>::infinity();
  return target;
}

// A checklist entry judged for a target: the verdict, the node's centre of mass (image shift
// included), B_max, coefficients and children (when it is to be opened).
struct GravityTree::Judged {
  Verdict verdict;
  double cm[3];
  double bmax;
  const float *field;
  const double *folded;
  Check children[2];
};

PKDDEM_INLINE GravityTree::Judged GravityTree::judge_entry(const Check &e,
                                                           const WalkTarget &target,
                                                           const Descent &d) const
{
  static_assert(sizeof(Check) == 8, "checklists stay compact");
  const bool softened = opt_.softening != GravitySoftening::none;
  const int small = gravity::small_cell_limit(opt_.order);
  const bool local = e.forest == GravityForest::local;
  const GravityNode &nd = local ? nodes_[e.node] : d.in.nodes[e.node];
  Judged j;
  if (local) {
    const Vec3 &S = d.shifts[e.shift];
    j.cm[0] = nd.cm[0] + S.x;
    j.cm[1] = nd.cm[1] + S.y;
    j.cm[2] = nd.cm[2] + S.z;
  } else {
    for (int k = 0; k < 3; k++) j.cm[k] = nd.cm[k];
  }
  j.bmax = nd.bmax;
  j.verdict = gravity::judge(nd, j.cm, target.lo, target.hi, target.eps_max, softened, small);
  // an imported cell whose particles did not arrive (a bad link) is used as a cell
  if (j.verdict == Verdict::particles && !nd.holds_particles()) j.verdict = Verdict::cell;
  j.field = &(local ? field_f_ : d.in.field_f)[size_t(e.node) * kMultipoleSize];
  j.folded = &(local ? local_moments_ : d.in.local_moments)[size_t(e.node) * kLocalTerms];
  j.children[0] = {nd.left, e.shift, e.forest};
  j.children[1] = {nd.right, e.shift, e.forest};
  return j;
}

void GravityTree::sift(const WalkTarget &target, const std::vector<Check> &list,
                       std::vector<Check> &kept, Descent &d) const
{
  std::vector<Check> &work = d.lists.work;
  work.assign(list.rbegin(), list.rend());
  kept.clear();
  d.lists.far.clear();
  while (!work.empty()) {
    const Check e = work.back();
    work.pop_back();
    const Judged j = judge_entry(e, target, d);
    if (j.verdict == Verdict::cell && gravity::far_from(target.centre, target.far2, j.cm)) {
      d.lists.far.add(j.cm[0], j.cm[1], j.cm[2], j.folded);
    } else if (j.verdict == Verdict::open && j.bmax > target.radius) {    // the larger one opens
      work.push_back(j.children[1]);
      work.push_back(j.children[0]);
    } else {
      kept.push_back(e);
    }
  }
}

void GravityTree::walk(const WalkTarget &target, const std::vector<Check> &list, Descent &d) const
{
  Lists &lists = d.lists;
  std::vector<Check> &work = lists.work;
  work.assign(list.rbegin(), list.rend());
  while (!work.empty()) {
    const Check e = work.back();
    work.pop_back();
    const Judged j = judge_entry(e, target, d);
    switch (j.verdict) {
      case Verdict::cell:
        lists.add_cell(target, j.cm[0], j.cm[1], j.cm[2], j.field, j.folded);
        break;
      case Verdict::open:
        work.push_back(j.children[1]);
        work.push_back(j.children[0]);
        break;
      case Verdict::particles:
        if (e.forest == GravityForest::local) {
          const GravityNode &nd = nodes_[e.node];
          const Vec3 &S = d.shifts[e.shift];
          const int k = nd.first;
          lists.particles.add_range(nd.count, &x_[k], &y_[k], &z_[k], &m_[k], &eps_[k], S.x, S.y,
                                    S.z);
        } else {
          const GravityNode &nd = d.in.nodes[e.node];
          const GravityImportedForest &p = d.in;
          for (int k = nd.first; k < nd.first + nd.count; k++)
            lists.particles.add(p.x[k], p.y[k], p.z[k], p.m[k], p.eps[k]);
        }
        break;
    }
  }
}

void GravityTree::descend(int index, const double *parent_local, const double *parent_centre,
                          const std::vector<Check> &list, size_t depth, Descent &d) const
{
  const GravityNode &nd = nodes_[index];
  const WalkTarget target = walk_target(nd, d);
  double local[kLocalSize] = {};
  bool has_local = false;
  if (parent_local) {
    const double shift[3] = {target.centre[0] - parent_centre[0],
                             target.centre[1] - parent_centre[1],
                             target.centre[2] - parent_centre[2]};
    local_shift(parent_local, shift, local);
    has_local = true;
  }
  if (gravity::is_walk_group(nd)) {
    evaluate_group(nd, target, list, has_local ? local : nullptr, d);
    return;
  }
  if (d.kept.size() <= depth) d.kept.resize(depth + 1);
  std::vector<Check> &kept = d.kept[depth];
  sift(target, list, kept, d);
  if (d.lists.far.size() > 0) {
    gravity::add_far_expansions(d.lists.far, opt_.order, target.centre, local);
    has_local = true;
    d.pc += double(nd.count) * d.lists.far.size();
    d.far += double(nd.count) * d.lists.far.size();
  }
  descend(nd.left, has_local ? local : nullptr, target.centre, kept, depth + 1, d);
  descend(nd.right, has_local ? local : nullptr, target.centre, kept, depth + 1, d);
}

void GravityTree::evaluate_group(const GravityNode &nd, const WalkTarget &target,
                                 const std::vector<Check> &list, double *local,
                                 Descent &d) const
{
  Targets &t = d.t;
  Lists &lists = d.lists;
  t.n = nd.count;
  t.padded = (t.n + gravity::kLanes - 1) / gravity::kLanes * gravity::kLanes;
  for (int i = 0; i < t.padded; i++) {
    const int k = nd.first + (i < t.n ? i : 0);
    t.x[i] = x_[k];
    t.y[i] = y_[k];
    t.z[i] = z_[k];
    t.eps[i] = eps_[k];
    t.ax[i] = t.ay[i] = t.az[i] = t.pot[i] = 0.0;
  }
  lists.particles.clear();
  lists.cells.clear();
  lists.far.clear();
  walk(target, list, d);
  if (opt_.theta > 0.0)
    gravity::run_pp_float(opt_.softening, t, d.ft, d.float_particles, lists.particles,
                          target.centre, d.units);
  else
    gravity::run_pp(opt_.softening, t, lists.particles, float_sl_);
  gravity::run_pc(opt_, t, d.ft, lists.cells, target.centre, d.units);
  double full[kLocalSize] = {};
  if (local) std::memcpy(full, local, sizeof full);
  if (lists.far.size() > 0) {
    gravity::add_far_expansions(lists.far, opt_.order, target.centre, full);
  }
  if (local || lists.far.size() > 0)
    local_evaluate(full, target.centre, t.n, t.x.data(), t.y.data(), t.z.data(), t.ax.data(),
                   t.ay.data(), t.az.data(), t.pot.data());
  d.pp += double(nd.count) * lists.particles.size();
  d.pc += double(nd.count) * (lists.cells.size() + lists.far.size());
  d.far += double(nd.count) * lists.far.size();
  for (int i = 0; i < nd.count; i++) {
    const int k = nd.first + i;
    double self = 0.0;    // the kernels' r = 0 self pair of a softened particle
    if (eps_[k] > 0.0) {
      if (opt_.softening == GravitySoftening::spline)
        self = -gravity::kSplineSelf * m_[k] / eps_[k];
      if (opt_.softening == GravitySoftening::plummer) self = -m_[k] / eps_[k];
    }
    const int out = perm_[k];
    if (d.acc) {
      d.acc[3 * out] += opt_.G * t.ax[i];
      d.acc[3 * out + 1] += opt_.G * t.ay[i];
      d.acc[3 * out + 2] += opt_.G * t.az[i];
    }
    if (d.pot) d.pot[out] += opt_.G * (t.pot[i] - self);
  }
}

void GravityTree::evaluate(const std::vector<const GravityExport *> &imported,
                           const GravityCellRecord *global_moments, double *acc, double *pot,
                           GravityStats *stats) const
{
  const double start = clock_seconds();
  // Imported trees: one forest, walked per group like this tree.
  GravityImportedForest in;
  import_forest(imported, in);
  const FloatUnits units{float_sl_, float_sm_};

  // Far cells act through local expansions, but not with Plummer softening (its accepted
  // cells keep a softened monopole).
  const double far_ratio = gravity::kFarRatio / std::max(opt_.theta, 1e-300);
  Descent d(in, acc, pot, units, opt_.theta > 0.0 && opt_.softening != GravitySoftening::plummer,
            far_ratio * far_ratio);
  int max_group = 0;
  for (int g : groups_) max_group = std::max(max_group, nodes_[g].count);
  d.t.resize((max_group + gravity::kLanes - 1) / gravity::kLanes * gravity::kLanes);
  for (int s = 0; s < shift_count(); s++) d.shifts.push_back(shift_vector(s));
  if (!nodes_.empty()) {
    // the root's checklist: this tree under every image shift, and the imported roots
    std::vector<Check> roots;
    for (int s = 0; s < shift_count(); s++)
      roots.push_back({0, static_cast<unsigned>(s), GravityForest::local});
    for (int r : in.roots) roots.push_back({r, 0u, GravityForest::imported});
    descend(0, nullptr, nullptr, roots, 0, d);
  }

  if (opt_.periodic && n_ > 0) {
    const Vec3 centre = opt_.box_lo + 0.5 * opt_.box_len;
    const GravityCellRecord own = global_moments ? GravityCellRecord{} : total_moments(centre);
    const EwaldCorrection ewald(opt_, global_moments ? *global_moments : own);
    for (int k = 0; k < n_; k++) {
      double p = 0.0;
      Vec3 a{};
      ewald.add({x_[k], y_[k], z_[k]}, p, a);
      const int out = perm_[k];
      if (acc) {
        acc[3 * out] += a.x;
        acc[3 * out + 1] += a.y;
        acc[3 * out + 2] += a.z;
      }
      if (pot) pot[out] += p;
    }
  }
  if (stats) {
    stats->pp += d.pp;
    stats->pc += d.pc;
    stats->far += d.far;
    stats->build_seconds += build_seconds_;
    stats->walk_seconds += clock_seconds() - start;
  }
}

}    // namespace pkddem
