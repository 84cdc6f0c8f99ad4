// pkddem: the gravity tree's build: the k-D tree over the particles, the cells' moments,
// opening radii and fields, and the walk groups (gravity_tree.h).
#include "gravity_tree.h"

#include "gravity_kernels.h"
#include "gravity_opening.h"
#include "local_expansion.h"
#include "multipole.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace pkddem {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

double GravityTree::clock_seconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

GravityTree::GravityTree(const GravityOptions &options) : opt_(options)
{
  opt_.order = std::clamp(opt_.order, 0, kMultipoleMaxOrder);
  opt_.bucket = std::max(1, opt_.bucket);
  opt_.ewald_replicas = std::max(1, opt_.ewald_replicas);
}

Vec3 GravityTree::shift_vector(int s) const
{
  if (!opt_.periodic) return {0.0, 0.0, 0.0};
  // s over (-R..R)^3, x fastest; the middle one is the box itself
  const int R = opt_.ewald_replicas, side = 2 * R + 1;
  return {(s % side - R) * opt_.box_len.x, (s / side % side - R) * opt_.box_len.y,
          (s / (side * side) - R) * opt_.box_len.z};
}

namespace {
// what the partition moves: the position and where the rest is (32 bytes, not 48 with the
// mass and softening: the partition's swaps are most of the build)
struct BuildParticle {
  double x[3];
  int index;
};
}    // namespace

bool GravityTree::coincident_unsoftened(int &i, int &j) const
{
  auto same = [&](int a, int b) {
    return x_[a] == x_[b] && y_[a] == y_[b] && z_[a] == z_[b] && eps_[a] + eps_[b] == 0.0;
  };
  for (const GravityNode &nd : nodes_) {
    if (nd.left >= 0) {
      // a cell split only by count (all its particles at one point): its halves' particles
      // coincide across them
      const bool point = nd.lo[0] == nd.hi[0] && nd.lo[1] == nd.hi[1] && nd.lo[2] == nd.hi[2];
      if (!point) continue;
      for (int b = nd.first + 1; b < nd.first + nd.count; b++)
        if (same(nd.first, b)) {
          i = perm_[nd.first];
          j = perm_[b];
          return true;
        }
      continue;
    }
    for (int a = nd.first; a < nd.first + nd.count; a++)
      for (int b = a + 1; b < nd.first + nd.count; b++)
        if (same(a, b)) {
          i = perm_[a];
          j = perm_[b];
          return true;
        }
  }
  return false;
}

void GravityTree::build(int n, const double *x, const double *m, const double *eps)
{
  const double start = clock_seconds();
  n_ = n;
  std::vector<BuildParticle> p(n);
  for (int i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) p[i].x[d] = x[3 * i + d];
    if (opt_.periodic) {
      const double lo[3] = {opt_.box_lo.x, opt_.box_lo.y, opt_.box_lo.z};
      const double len[3] = {opt_.box_len.x, opt_.box_len.y, opt_.box_len.z};
      for (int d = 0; d < 3; d++) {
        double u = p[i].x[d] - lo[d];
        u -= len[d] * std::floor(u / len[d]);
        if (u >= len[d]) u = 0.0;    // round-off of a coordinate just below lo
        p[i].x[d] = lo[d] + u;
      }
    }
    p[i].index = i;
  }
  auto eps_of = [&](int i) {
    return opt_.softening == GravitySoftening::none ? 0.0 : (eps ? eps[i] : opt_.eps);
  };
  nodes_.clear();
  groups_.clear();
  moments_.clear();
  eps_max_ = 0.0;
  for (int i = 0; i < n; i++) eps_max_ = std::max(eps_max_, eps_of(i));

  // Top-down build over the particle array, partitioning it in place; a node's children are
  // built after it, and its moments once they are done.
  struct Pending {
    int node, first, count;
  };
  std::vector<Pending> todo;
  struct Bounds {
    double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    void add(const double *x)
    {
      for (int d = 0; d < 3; d++) {
        lo[d] = std::min(lo[d], x[d]);
        hi[d] = std::max(hi[d], x[d]);
      }
    }
  };
  auto bounds_of = [&](int first, int count) {
    Bounds b;
    for (int k = first; k < first + count; k++) b.add(p[k].x);
    return b;
  };
  auto make_node = [&](int first, int count, const Bounds &b) {
    GravityNode nd{};
    for (int d = 0; d < 3; d++) {
      nd.lo[d] = b.lo[d];
      nd.hi[d] = b.hi[d];
    }
    nd.first = first;
    nd.count = count;
    nd.left = nd.right = -1;
    nodes_.push_back(nd);
    return static_cast<int>(nodes_.size()) - 1;
  };
  if (n > 0) todo.push_back({make_node(0, n, bounds_of(0, n)), 0, n});
  while (!todo.empty()) {
    const Pending job = todo.back();
    todo.pop_back();
    if (job.count <= opt_.bucket) continue;
    const GravityNode &nd = nodes_[job.node];
    int axis = 0;
    for (int d = 1; d < 3; d++)
      if (nd.hi[d] - nd.lo[d] > nd.hi[axis] - nd.lo[axis]) axis = d;
    const double mid = 0.5 * (nd.lo[axis] + nd.hi[axis]);
    // partition in place (x[axis] < mid first), taking each side's bounds on the way, so
    // the children need no pass of their own
    Bounds lb, rb;
    BuildParticle *a = p.data() + job.first, *b = a + job.count;
    while (true) {
      while (a < b && a->x[axis] < mid) lb.add((a++)->x);
      while (a < b && !((b - 1)->x[axis] < mid)) rb.add((--b)->x);
      if (a >= b) break;
      std::swap(*a, *(b - 1));    // now *a belongs left, *(b - 1) right
      lb.add((a++)->x);
      rb.add((--b)->x);
    }
    int left_count = static_cast<int>(a - (p.data() + job.first));
    if (left_count == 0 || left_count == job.count) {    // coincident
      left_count = job.count / 2;
      lb = bounds_of(job.first, left_count);
      rb = bounds_of(job.first + left_count, job.count - left_count);
    }
    const int left = make_node(job.first, left_count, lb);
    const int right = make_node(job.first + left_count, job.count - left_count, rb);
    nodes_[job.node].left = left;
    nodes_[job.node].right = right;
    todo.push_back({right, job.first + left_count, job.count - left_count});
    todo.push_back({left, job.first, left_count});
  }

  perm_.resize(n);
  for (auto *v : {&x_, &y_, &z_, &m_, &eps_}) v->resize(n);
  for (int k = 0; k < n; k++) {
    const int i = p[k].index;
    perm_[k] = i;
    x_[k] = p[k].x[0];
    y_[k] = p[k].x[1];
    z_[k] = p[k].x[2];
    m_[k] = m[i];
    eps_[k] = eps_of(i);
  }
  // units of the float cell-particle kernel: powers of two near 1 / (tree size), 1 / (mass)
  float_sl_ = float_sm_ = 1.0;
  if (n > 0) {
    const GravityNode &root = nodes_[0];
    double size = 0.0, mass = 0.0;
    for (int d = 0; d < 3; d++) size = std::max(size, root.hi[d] - root.lo[d]);
    if (opt_.periodic) size = std::max({size, opt_.box_len.x, opt_.box_len.y, opt_.box_len.z});
    for (int k = 0; k < n; k++) mass += std::fabs(m_[k]);
    if (size > 0.0 && std::isfinite(size)) float_sl_ = std::ldexp(1.0, -std::ilogb(size));
    if (mass > 0.0 && std::isfinite(mass)) float_sm_ = std::ldexp(1.0, -std::ilogb(mass));
  }
  moments_.assign(nodes_.size() * kMultipoleSize, 0.0);
  field_.assign(nodes_.size() * kMultipoleSize, 0.0);
  field_f_.assign(nodes_.size() * kMultipoleSize, 0.0f);
  local_moments_.assign(nodes_.size() * kLocalTerms, 0.0);
  // children have larger indices than their parent: finish in reverse
  for (int i = static_cast<int>(nodes_.size()) - 1; i >= 0; i--) finish_node(i);
  // walk groups: the largest cells of at most kGroup particles (or leaves, if larger)
  if (!nodes_.empty()) {
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const GravityNode &nd = nodes_[i];
      if (gravity::is_walk_group(nd)) {
        groups_.push_back(i);
      } else {
        stack.push_back(nd.right);
        stack.push_back(nd.left);
      }
    }
  }
  build_seconds_ = clock_seconds() - start;
}

void GravityTree::finish_node(int index)
{
  GravityNode &nd = nodes_[index];
  double *mom = &moments_[index * kMultipoleSize];
  const int order = opt_.order;
  double mass = 0.0, c[3] = {0.0, 0.0, 0.0};
  nd.eps_max = 0.0;
  if (nd.left < 0) {
    for (int k = nd.first; k < nd.first + nd.count; k++) {
      mass += m_[k];
      c[0] += m_[k] * x_[k];
      c[1] += m_[k] * y_[k];
      c[2] += m_[k] * z_[k];
      nd.eps_max = std::max(nd.eps_max, eps_[k]);
    }
  } else {
    for (int child : {nd.left, nd.right}) {
      const GravityNode &ch = nodes_[child];
      const double mc = moments_[child * kMultipoleSize];
      mass += mc;
      for (int d = 0; d < 3; d++) c[d] += mc * ch.cm[d];
      nd.eps_max = std::max(nd.eps_max, ch.eps_max);
    }
  }
  for (int d = 0; d < 3; d++)
    nd.cm[d] = mass > 0.0 ? c[d] / mass : 0.5 * (nd.lo[d] + nd.hi[d]);
  // keep the centre inside the box against round-off
  for (int d = 0; d < 3; d++) nd.cm[d] = std::clamp(nd.cm[d], nd.lo[d], nd.hi[d]);
  const Vec3 cm = Vec3::load(nd.cm);
  double corner2 = 0.0;    // farthest corner of the box from cm
  for (int d = 0; d < 3; d++) {
    const double e = std::max(nd.cm[d] - nd.lo[d], nd.hi[d] - nd.cm[d]);
    corner2 += e * e;
  }
  if (nd.left < 0) {
    double b2 = 0.0;
    for (int k = nd.first; k < nd.first + nd.count; k++) {
      const Vec3 dk = Vec3{x_[k], y_[k], z_[k]} - cm;
      multipole_add_point(mom, order, dk, m_[k]);
      b2 = std::max(b2, norm2(dk));
    }
    nd.bmax = std::sqrt(b2);
  } else {
    double b = 0.0;
    for (int child : {nd.left, nd.right}) {
      const GravityNode &ch = nodes_[child];
      const Vec3 shift = Vec3::load(ch.cm) - cm;
      multipole_shift_add(&moments_[child * kMultipoleSize], order, shift, mom);
      b = std::max(b, norm(shift) + ch.bmax);
    }
    nd.bmax = std::min(b, std::sqrt(corner2));
  }
  nd.r_open2 = gravity::opening_radius2(nd.bmax, opt_.theta);
  multipole_field(mom, order, &field_[index * kMultipoleSize]);
  local_moments(mom, order, &local_moments_[index * kLocalTerms]);
  gravity::float_field(&field_[index * kMultipoleSize], {float_sl_, float_sm_},
              &field_f_[index * kMultipoleSize]);
}

GravityCellRecord GravityTree::total_moments(const Vec3 &center) const
{
  GravityCellRecord rec{};
  center.store(rec.center);
  double r2 = 0.0;
  for (int k = 0; k < n_; k++) {
    const Vec3 d = Vec3{x_[k], y_[k], z_[k]} - center;
    multipole_add_point(rec.moments, kMultipoleMaxOrder, d, m_[k]);
    r2 = std::max(r2, norm2(d));
  }
  rec.radius = std::sqrt(r2);
  return rec;
}

}    // namespace pkddem
