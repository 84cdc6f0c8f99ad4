// pkddem: locally essential trees (gravity_essential_tree.h): a tree's export for another
// rank's target box, the receiver's import of the pieces into one forest, and the wire format.
#include "gravity_essential_tree.h"

#include "gravity_kernels.h"
#include "gravity_opening.h"
#include "gravity_tree.h"
#include "local_expansion.h"
#include "multipole.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <type_traits>

namespace pkddem {

namespace {
constexpr std::size_t kNodeDoubles = sizeof(GravityNodeRecord) / sizeof(double);
constexpr std::size_t kParticleDoubles = sizeof(GravityParticleRecord) / sizeof(double);
static_assert(sizeof(GravityNodeRecord) % sizeof(double) == 0, "nodes travel as doubles");
static_assert(sizeof(GravityParticleRecord) % sizeof(double) == 0, "particles travel as doubles");
static_assert(std::is_trivially_copyable_v<GravityNodeRecord> &&
                  std::is_trivially_copyable_v<GravityParticleRecord>,
              "records are copied as bytes");

// The conversion between a cell and its wire record, both ways. node_record: the fields of
// cell nd the receiver's opening test reads, its centre moved by the image shift, and its
// moments when given (nullptr: a cell only ever put on the p-list sends none); no links yet
// (the export sets child or first).
GravityNodeRecord node_record(const GravityNode &nd, const Vec3 &shift, const double *moments)
{
  GravityNodeRecord rec{};
  rec.cell.center[0] = nd.cm[0] + shift.x;
  rec.cell.center[1] = nd.cm[1] + shift.y;
  rec.cell.center[2] = nd.cm[2] + shift.z;
  rec.cell.radius = nd.bmax;
  rec.eps_max = nd.eps_max;
  rec.count = nd.count;
  rec.child = rec.first = -1.0;
  if (moments) std::memcpy(rec.cell.moments, moments, sizeof rec.cell.moments);
  return rec;
}

// imported_node: record i of an export of nn nodes and np particles as a cell of the
// receiver's forest, whose nodes and particles of that export start at base and pbase;
// r_open2 for the receiver's theta. Links are checked (children after their parent,
// particles in range): a bad one is dropped, and the node used as a cell.
GravityNode imported_node(const GravityNodeRecord &rec, double theta, long long i, long long nn,
                          long long np, long long base, long long pbase)
{
  GravityNode nd{};
  for (int d = 0; d < 3; d++) nd.cm[d] = rec.cell.center[d];
  nd.bmax = rec.cell.radius;
  nd.eps_max = rec.eps_max;
  nd.count = static_cast<int>(rec.count);
  nd.r_open2 = gravity::opening_radius2(nd.bmax, theta);
  const long long child = static_cast<long long>(rec.child);
  const long long first = static_cast<long long>(rec.first);
  const bool children = rec.child >= 0.0 && child > i && child + 1 < nn;
  nd.left = children ? static_cast<int>(base + child) : -1;
  nd.right = children ? nd.left + 1 : -1;
  nd.first = rec.first >= 0.0 && nd.count >= 0 && first + nd.count <= np
      ? static_cast<int>(pbase + first)
      : -1;
  return nd;
}
}    // namespace

bool GravityTree::accepts(const GravityNode &cell, const Vec3 &shift, const double *lo,
                          const double *hi, double target_eps_max, bool &as_particles) const
{
  const double c[3] = {cell.cm[0] + shift.x, cell.cm[1] + shift.y, cell.cm[2] + shift.z};
  const bool softened = opt_.softening != GravitySoftening::none;
  if (!gravity::opens_far(cell, c, lo, hi, softened, target_eps_max)) return false;
  as_particles = cell.count <= gravity::small_cell_limit(opt_.order);
  return true;
}

void GravityTree::export_shifted(const Vec3 &lo, const Vec3 &hi, double target_eps_max,
                                 const Vec3 &shift, GravityExport &out) const
{
  const double blo[3] = {lo.x, lo.y, lo.z}, bhi[3] = {hi.x, hi.y, hi.z};
  const int small = gravity::small_cell_limit(opt_.order);
  struct Job {
    int node;      // in this tree
    size_t rec;    // in out.nodes
  };
  std::vector<Job> stack{{0, out.nodes.size()}};
  out.roots.push_back(static_cast<int>(out.nodes.size()));
  out.nodes.emplace_back();
  while (!stack.empty()) {
    const Job job = stack.back();
    stack.pop_back();
    const GravityNode &nd = nodes_[job.node];
    // smaller ones only ever go on the p-list: no moments
    GravityNodeRecord rec =
        node_record(nd, shift, nd.count > small ? &moments_[job.node * kMultipoleSize] : nullptr);
    bool as_particles = false;
    if (accepts(nd, shift, blo, bhi, target_eps_max, as_particles) && !as_particles) {
      // accepted by every point of the box: a childless cell
    } else if (nd.left < 0 || nd.count <= small) {
      rec.first = static_cast<double>(out.particles.size());
      for (int k = nd.first; k < nd.first + nd.count; k++)
        out.particles.push_back({{x_[k] + shift.x, y_[k] + shift.y, z_[k] + shift.z}, m_[k],
                                 eps_[k]});
    } else {
      const size_t child = out.nodes.size();
      rec.child = static_cast<double>(child);
      out.nodes.resize(child + 2);
      stack.push_back({nd.right, child + 1});
      stack.push_back({nd.left, child});
    }
    out.nodes[job.rec] = rec;
  }
}

void GravityTree::export_for(const Vec3 &lo, const Vec3 &hi, GravityExport &out) const
{
  const bool softened = opt_.softening != GravitySoftening::none;
  export_for(lo, hi, out, softened ? std::max(eps_max_, opt_.eps) : 0.0);
}

void GravityTree::export_for(const Vec3 &lo, const Vec3 &hi, GravityExport &out,
                             double target_eps_max) const
{
  if (nodes_.empty()) return;
  for (int s = 0; s < shift_count(); s++)
    export_shifted(lo, hi, target_eps_max, shift_vector(s), out);
}

// The imported pieces, flattened into one forest: each piece's indices moved by the nodes and
// particles before it. Links are checked (children after their parent, particles in range); a
// node with a bad link is used as a cell.
void GravityTree::import_forest(const std::vector<const GravityExport *> &imported,
                                GravityImportedForest &in) const
{
  const gravity::FloatUnits units{float_sl_, float_sm_};
  const int small = gravity::small_cell_limit(opt_.order);
  size_t total = 0;
  for (const GravityExport *e : imported)
    if (e) total += e->nodes.size();
  in.nodes.reserve(total);
  in.field_f.assign(total * kMultipoleSize, 0.0f);
  in.local_moments.assign(total * kLocalTerms, 0.0);
  double field[kMultipoleSize];
  for (const GravityExport *e : imported) {
    if (!e) continue;
    const long long base = static_cast<long long>(in.nodes.size());
    const long long pbase = static_cast<long long>(in.x.size());
    const long long nn = static_cast<long long>(e->nodes.size());
    const long long np = static_cast<long long>(e->particles.size());
    for (const auto &q : e->particles) {
      in.x.push_back(q.x[0]);
      in.y.push_back(q.x[1]);
      in.z.push_back(q.x[2]);
      in.m.push_back(q.m);
      in.eps.push_back(q.eps);
    }
    for (int r : e->roots)
      if (r >= 0 && r < nn) in.roots.push_back(static_cast<int>(base + r));
    for (long long i = 0; i < nn; i++) {
      const GravityNodeRecord &rec = e->nodes[i];
      const GravityNode nd = imported_node(rec, opt_.theta, i, nn, np, base, pbase);
      if (!nd.holds_particles() || nd.count > small) {    // may be used as a cell
        multipole_field(rec.cell.moments, opt_.order, field);
        gravity::float_field(field, units, &in.field_f[(base + i) * kMultipoleSize]);
        local_moments(rec.cell.moments, opt_.order, &in.local_moments[(base + i) * kLocalTerms]);
      }
      in.nodes.push_back(nd);
    }
  }
}

GravityTargetBox gravity_target_box(int n, const double *x, const double *eps, double eps_floor)
{
  GravityTargetBox box;
  box.eps_max = eps_floor;
  if (eps)
    for (int k = 0; k < n; k++) box.eps_max = std::max(box.eps_max, eps[k]);
  if (n <= 0) return box;
  box.has_targets = true;
  double lo[3] = {x[0], x[1], x[2]}, hi[3] = {x[0], x[1], x[2]};
  for (int k = 0; k < n; k++)
    for (int d = 0; d < 3; d++) {
      lo[d] = std::min(lo[d], x[3 * k + d]);
      hi[d] = std::max(hi[d], x[3 * k + d]);
    }
  box.lo = Vec3::load(lo);
  box.hi = Vec3::load(hi);
  return box;
}

void gravity_target_box_pack(const GravityTargetBox &box, double *out)
{
  box.lo.store(out);
  box.hi.store(out + 3);
  out[6] = box.has_targets ? 1.0 : 0.0;
  out[7] = box.eps_max;
}

GravityTargetBox gravity_target_box_unpack(const double *in)
{
  GravityTargetBox box;
  box.lo = Vec3::load(in);
  box.hi = Vec3::load(in + 3);
  box.has_targets = in[6] != 0.0;
  box.eps_max = in[7];
  return box;
}

void gravity_export_pack(const GravityExport &piece, std::vector<double> &out)
{
  out.push_back(static_cast<double>(piece.roots.size()));
  out.push_back(static_cast<double>(piece.nodes.size()));
  out.push_back(static_cast<double>(piece.particles.size()));
  out.insert(out.end(), piece.roots.begin(), piece.roots.end());
  const std::size_t at = out.size();
  out.resize(at + kNodeDoubles * piece.nodes.size() +
             kParticleDoubles * piece.particles.size());
  double *to = out.data() + at;
  if (!piece.nodes.empty())
    std::memcpy(to, piece.nodes.data(), sizeof(GravityNodeRecord) * piece.nodes.size());
  to += kNodeDoubles * piece.nodes.size();
  if (!piece.particles.empty())
    std::memcpy(to, piece.particles.data(), sizeof(GravityParticleRecord) * piece.particles.size());
}

bool gravity_export_unpack(const double *in, std::size_t count, GravityExport &out)
{
  out.clear();
  if (count < 3) return false;
  const double counts[3] = {in[0], in[1], in[2]};
  // counts that are not whole, or beyond any message, are no counts
  for (double c : counts)
    if (!(c >= 0.0 && c <= static_cast<double>(count)) || c != std::floor(c)) return false;
  const auto nroots = static_cast<std::size_t>(counts[0]);
  const auto nnodes = static_cast<std::size_t>(counts[1]);
  const auto nparticles = static_cast<std::size_t>(counts[2]);
  if (3 + nroots + kNodeDoubles * nnodes + kParticleDoubles * nparticles != count) return false;
  in += 3;
  out.roots.assign(in, in + nroots);
  in += nroots;
  out.nodes.resize(nnodes);
  out.particles.resize(nparticles);
  if (nnodes) std::memcpy(out.nodes.data(), in, sizeof(GravityNodeRecord) * nnodes);
  in += kNodeDoubles * nnodes;
  if (nparticles)
    std::memcpy(out.particles.data(), in, sizeof(GravityParticleRecord) * nparticles);
  return true;
}

std::string gravity_export_size_problem(std::size_t values, int to_rank, std::size_t nodes,
                                        std::size_t particles, std::size_t limit)
{
  if (values <= limit) return "";
  const double gib = static_cast<double>(values) * sizeof(double) / (1024.0 * 1024.0 * 1024.0);
  char size[32];
  std::snprintf(size, sizeof size, "%.1f", gib);
  return "the locally essential trees this rank sends hold " + std::to_string(values) +
         " doubles (" + size + " GiB) by rank " + std::to_string(to_rank) + " (whose piece has " +
         std::to_string(nodes) + " cells and " + std::to_string(particles) +
         " particles), beyond the " + std::to_string(limit) +
         " one MPI message can count: run on more MPI ranks (smaller domains send less), raise "
         "theta (fewer cells are opened for other ranks), or balance the domains (balance, fix "
         "balance) so that no rank holds far more atoms than the others";
}

}    // namespace pkddem
