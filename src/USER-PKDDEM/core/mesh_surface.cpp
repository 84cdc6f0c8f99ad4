#include "mesh_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace pkddem {

namespace {

Vec3 unit(const Vec3 &v) { return (1.0 / norm(v)) * v; }

Vec3 min_of(const Vec3 &a, const Vec3 &b)
{
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
Vec3 max_of(const Vec3 &a, const Vec3 &b)
{
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}

// Fills a CSR table (start has n + 1 entries) from (row, value) pairs.
void fill_csr(int n, const std::vector<std::pair<int, int>> &pairs, std::vector<int> &start,
              std::vector<int> &values)
{
  start.assign(n + 1, 0);
  for (const auto &p : pairs) start[p.first + 1]++;
  for (int i = 0; i < n; i++) start[i + 1] += start[i];
  values.assign(pairs.size(), 0);
  std::vector<int> at(start.begin(), start.end() - 1);
  for (const auto &p : pairs) values[at[p.first]++] = p.second;
}

}    // namespace

std::string MeshSurface::build(const std::vector<std::array<Vec3, 3>> &triangles,
                               double weld_fraction)
{
  vertices_.clear();
  facets_.clear();
  edges_.clear();
  cell_start_.clear();
  cell_facets_.clear();
  dims_ = {0, 0, 0};
  if (triangles.empty()) return "the mesh has no facets";

  Vec3 lo = triangles[0][0], hi = lo;
  for (const auto &t : triangles)
    for (const Vec3 &p : t) {
      lo = min_of(lo, p);
      hi = max_of(hi, p);
    }
  size_ = norm(hi - lo);
  if (!(size_ > 0.0) || !std::isfinite(size_)) return "the mesh has no extent";
  eps_ = 1e-12 * size_;
  const double weld = weld_fraction * size_;

  // weld corners: a hash of cells of side `weld`, each corner compared with the vertices of
  // its cell and the 26 around it
  std::unordered_map<std::int64_t, std::vector<int>> cells;
  auto cell_key = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return (i * 73856093) ^ (j * 19349663) ^ (k * 83492791);
  };
  auto weld_corner = [&](const Vec3 &p) {
    const std::int64_t i = static_cast<std::int64_t>(std::floor((p.x - lo.x) / weld));
    const std::int64_t j = static_cast<std::int64_t>(std::floor((p.y - lo.y) / weld));
    const std::int64_t k = static_cast<std::int64_t>(std::floor((p.z - lo.z) / weld));
    for (int di = -1; di <= 1; di++)
      for (int dj = -1; dj <= 1; dj++)
        for (int dk = -1; dk <= 1; dk++) {
          const auto found = cells.find(cell_key(i + di, j + dj, k + dk));
          if (found == cells.end()) continue;
          for (int v : found->second)
            if (norm(vertices_[v] - p) <= weld) return v;
        }
    vertices_.push_back(p);
    const int v = static_cast<int>(vertices_.size()) - 1;
    cells[cell_key(i, j, k)].push_back(v);
    return v;
  };

  std::unordered_map<std::int64_t, int> edge_of;
  std::unordered_map<std::int64_t, int> seen_facet;    // a facet given twice counts once
  std::vector<std::array<int, 3>> corners;
  for (const auto &t : triangles) {
    std::array<int, 3> v = {weld_corner(t[0]), weld_corner(t[1]), weld_corner(t[2])};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;
    const Vec3 n = cross(vertices_[v[1]] - vertices_[v[0]], vertices_[v[2]] - vertices_[v[0]]);
    if (!(norm(n) > 0.0)) continue;
    std::array<int, 3> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const std::int64_t key = (static_cast<std::int64_t>(sorted[0]) * 2097152 + sorted[1]) *
            2097152 + sorted[2];
    if (!seen_facet.emplace(key, 1).second) continue;
    corners.push_back(v);
  }
  if (corners.empty()) return "the mesh has no facets with an area";

  const std::int64_t nv = static_cast<std::int64_t>(vertices_.size());
  for (const auto &v : corners) {
    Facet f;
    f.vertex = v;
    f.normal = unit(cross(vertices_[v[1]] - vertices_[v[0]], vertices_[v[2]] - vertices_[v[0]]));
    const int fid = static_cast<int>(facets_.size());
    for (int k = 0; k < 3; k++) {
      const int a = v[k], b = v[(k + 1) % 3];
      f.inward[k] = unit(cross(f.normal, vertices_[b] - vertices_[a]));
      const int lo_v = std::min(a, b), hi_v = std::max(a, b);
      const std::int64_t key = lo_v * nv + hi_v;
      auto found = edge_of.find(key);
      if (found == edge_of.end()) {
        Edge e;
        e.vertex = {lo_v, hi_v};
        e.direction = unit(vertices_[hi_v] - vertices_[lo_v]);
        edges_.push_back(e);
        found = edge_of.emplace(key, static_cast<int>(edges_.size()) - 1).first;
      }
      f.edge[k] = found->second;
      edges_[found->second].facets.emplace_back(fid, k);
    }
    facets_.push_back(f);
  }

  std::vector<std::pair<int, int>> vertex_edge, vertex_facet;
  for (std::size_t e = 0; e < edges_.size(); e++)
    for (int v : edges_[e].vertex) vertex_edge.emplace_back(v, static_cast<int>(e));
  for (std::size_t f = 0; f < facets_.size(); f++)
    for (int v : facets_[f].vertex) vertex_facet.emplace_back(v, static_cast<int>(f));
  fill_csr(static_cast<int>(nv), vertex_edge, vertex_edge_start_, vertex_edges_);
  fill_csr(static_cast<int>(nv), vertex_facet, vertex_facet_start_, vertex_facets_);
  build_grid(0.0);
  return "";
}

void MeshSurface::build_grid(double reach)
{
  const int nf = static_cast<int>(facets_.size());
  if (nf == 0) return;
  Vec3 lo = vertices_[0], hi = lo;
  for (const Vec3 &p : vertices_) {
    lo = min_of(lo, p);
    hi = max_of(hi, p);
  }
  // cells of the facets' median extent, or of the reach if larger, and not many more cells
  // than facets (a few large facets in a big box)
  std::vector<double> extents(nf);
  for (int f = 0; f < nf; f++) {
    const Facet &t = facets_[f];
    const Vec3 a = vertices_[t.vertex[0]], b = vertices_[t.vertex[1]], c = vertices_[t.vertex[2]];
    const Vec3 span = max_of(max_of(a, b), c) - min_of(min_of(a, b), c);
    extents[f] = std::max({span.x, span.y, span.z});
  }
  std::nth_element(extents.begin(), extents.begin() + nf / 2, extents.end());
  cell_ = std::max({extents[nf / 2], reach, 1e-6 * size_});
  const double max_cells = std::max(1000.0, 8.0 * nf);
  const Vec3 span = hi - lo;
  auto count = [&](double c) {
    return std::floor(span.x / c + 1.0) * std::floor(span.y / c + 1.0) *
        std::floor(span.z / c + 1.0);
  };
  while (count(cell_) > max_cells) cell_ *= 1.25;
  lo_ = lo;
  dims_ = {static_cast<int>(span.x / cell_) + 1, static_cast<int>(span.y / cell_) + 1,
           static_cast<int>(span.z / cell_) + 1};

  auto index = [&](double x, double origin, int n) {
    return std::clamp(static_cast<int>(std::floor((x - origin) / cell_)), 0, n - 1);
  };
  // the last cell of [lo, hi): below hi's cell when hi is on its lower side
  auto last = [&](double lo, double hi, double origin, int n) {
    const int below = static_cast<int>(std::ceil((hi - origin) / cell_)) - 1;
    return std::clamp(below, index(lo, origin, n), index(hi, origin, n));
  };
  std::vector<std::pair<int, int>> cell_facet;
  for (int f = 0; f < nf; f++) {
    const Facet &t = facets_[f];
    const Vec3 a = vertices_[t.vertex[0]], b = vertices_[t.vertex[1]], c = vertices_[t.vertex[2]];
    const Vec3 flo = min_of(min_of(a, b), c), fhi = max_of(max_of(a, b), c);
    // cells [flo, fhi), half-open: a facet that ends on a cell's lower side is not in it (a
    // sphere whose box starts there is at least its radius away), so a grid-aligned mesh's
    // facets are each in one cell, not in four
    const int i1 = last(flo.x, fhi.x, lo_.x, dims_[0]), j1 = last(flo.y, fhi.y, lo_.y, dims_[1]),
              k1 = last(flo.z, fhi.z, lo_.z, dims_[2]);
    for (int i = index(flo.x, lo_.x, dims_[0]); i <= i1; i++)
      for (int j = index(flo.y, lo_.y, dims_[1]); j <= j1; j++)
        for (int k = index(flo.z, lo_.z, dims_[2]); k <= k1; k++)
          cell_facet.emplace_back((k * dims_[1] + j) * dims_[0] + i, f);
  }
  fill_csr(dims_[0] * dims_[1] * dims_[2], cell_facet, cell_start_, cell_facets_);
}

double MeshSurface::side(int f, int k, const Vec3 &c) const
{
  const Facet &t = facets_[f];
  return dot(c - vertices_[t.vertex[k]], t.inward[k]);
}

bool MeshSurface::face_interior(int f, const Vec3 &c) const
{
  return side(f, 0, c) > eps_ && side(f, 1, c) > eps_ && side(f, 2, c) > eps_;
}

bool MeshSurface::edge_passes(int e, const Vec3 &c) const
{
  const Edge &edge = edges_[e];
  // the nearest point inside the edge: the same numbers as nearest_feature and vertex_passes
  if (!(dot(c - vertices_[edge.vertex[0]], edge.direction) > eps_)) return false;
  if (!(-dot(c - vertices_[edge.vertex[1]], edge.direction) > eps_)) return false;
  for (const auto &fk : edge.facets)
    if (side(fk.first, fk.second, c) > eps_) return false;
  return true;
}

bool MeshSurface::vertex_passes(int v, const Vec3 &c) const
{
  const Vec3 rel = c - vertices_[v];
  for (int k = vertex_edge_start_[v]; k < vertex_edge_start_[v + 1]; k++) {
    const Edge &edge = edges_[vertex_edges_[k]];
    // along the edge away from v (negation is exact: the numbers edge_passes reads)
    const double along = edge.vertex[0] == v ? dot(rel, edge.direction)
                                             : -dot(c - vertices_[v], edge.direction);
    if (along > eps_) return false;
  }
  for (int k = vertex_facet_start_[v]; k < vertex_facet_start_[v + 1]; k++)
    if (face_interior(vertex_facets_[k], c)) return false;
  return true;
}

MeshFeature MeshSurface::nearest_feature(int f, const Vec3 &c, Vec3 &point) const
{
  const Facet &t = facets_[f];
  const double s[3] = {side(f, 0, c), side(f, 1, c), side(f, 2, c)};
  if (s[0] > eps_ && s[1] > eps_ && s[2] > eps_) {
    point = c - dot(c - vertices_[t.vertex[0]], t.normal) * t.normal;
    return {MeshFeatureKind::Face, f};
  }
  // outside (or on) an edge's line: the nearest point is on such an edge or at its ends
  MeshFeature best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; k++) {
    if (s[k] > eps_) continue;
    const Edge &edge = edges_[t.edge[k]];
    const Vec3 &a = vertices_[edge.vertex[0]], &b = vertices_[edge.vertex[1]];
    const double from_a = dot(c - a, edge.direction);
    const double from_b = -dot(c - b, edge.direction);
    MeshFeature feature;
    Vec3 p;
    if (!(from_a > eps_)) {
      feature = {MeshFeatureKind::Vertex, edge.vertex[0]};
      p = a;
    } else if (!(from_b > eps_)) {
      feature = {MeshFeatureKind::Vertex, edge.vertex[1]};
      p = b;
    } else {
      feature = {MeshFeatureKind::Edge, t.edge[k]};
      p = a + from_a * edge.direction;
    }
    const double d2 = norm2(c - p);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = feature;
      point = p;
    }
  }
  return best;
}

double MeshSurface::facet_distance(int f, const Vec3 &p) const
{
  Vec3 nearest;
  nearest_feature(f, p, nearest);
  return norm(p - nearest);
}

void MeshSurface::facets_near_brute_force(const Vec3 &centre, double reach,
                                          std::vector<int> &out) const
{
  out.clear();
  for (int f = 0; f < static_cast<int>(facets_.size()); f++)
    if (facet_distance(f, centre) < reach) out.push_back(f);
}

void MeshSurface::facets_near(const Vec3 &centre, double reach, std::vector<int> &out) const
{
  candidates(centre, reach, out);
  out.erase(std::remove_if(out.begin(), out.end(),
                           [&](int f) { return !(facet_distance(f, centre) < reach); }),
            out.end());
}

void MeshSurface::candidates(const Vec3 &centre, double reach, std::vector<int> &out) const
{
  out.clear();
  if (cell_start_.empty()) return;    // no facets
  int range[3][2];
  const double c[3] = {centre.x - lo_.x, centre.y - lo_.y, centre.z - lo_.z};
  for (int d = 0; d < 3; d++) {
    const double first = std::floor((c[d] - reach) / cell_);
    const double last = std::floor((c[d] + reach) / cell_);
    if (last < 0.0 || first >= dims_[d]) return;    // the sphere's box misses the grid
    range[d][0] = static_cast<int>(std::max(first, 0.0));
    range[d][1] = static_cast<int>(std::min(last, dims_[d] - 1.0));
  }
  for (int k = range[2][0]; k <= range[2][1]; k++)
    for (int j = range[1][0]; j <= range[1][1]; j++)
      for (int i = range[0][0]; i <= range[0][1]; i++) {
        const int cell = (k * dims_[1] + j) * dims_[0] + i;
        out.insert(out.end(), cell_facets_.begin() + cell_start_[cell],
                   cell_facets_.begin() + cell_start_[cell + 1]);
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

void MeshSurface::resolve(const Vec3 &centre, double radius, bool dedup,
                          std::vector<MeshContact> &out) const
{
  out.clear();
  thread_local std::vector<int> near;
  candidates(centre, radius, near);    // each is measured below
  for (int f : near) {
    MeshContact c;
    c.facet = f;
    c.feature = nearest_feature(f, centre, c.point);
    const Vec3 gap = centre - c.point;
    if (c.feature.kind == MeshFeatureKind::Face) {
      // along the facet's normal exactly (two-sided), as the plane and triangle walls
      const Vec3 &n = facets_[f].normal;
      const double d = dot(centre - vertices_[facets_[f].vertex[0]], n);
      c.distance = std::fabs(d);
      if (!(c.distance < radius)) continue;
      c.normal = d >= 0.0 ? n : -n;
    } else {
      const double d2 = norm2(gap);
      if (!(d2 < radius * radius)) continue;
      if (dedup && std::any_of(out.begin(), out.end(), [&](const MeshContact &o) {
            return o.feature == c.feature;
          }))
        continue;
      const bool passes = c.feature.kind == MeshFeatureKind::Edge
          ? edge_passes(c.feature.id, centre)
          : vertex_passes(c.feature.id, centre);
      if (!passes) continue;
      c.distance = std::sqrt(d2);
      c.normal = c.distance > 0.0 ? (1.0 / c.distance) * gap : facets_[f].normal;
    }
    c.overlap = radius - c.distance;
    out.push_back(c);
  }
  if (!dedup) return;
  // contacts of one smooth patch (features sharing a vertex, normals within smooth_angle):
  // one contact, the deepest. A sphere inside a faceted cylinder, where two facets meet at a
  // concave crease of a few degrees, touches both faces; centred where a ring's edge meets the
  // crease, it touches both ring edges there: it is one surface at either place.
  const double smooth_cos = std::cos(smooth_angle_);
  for (std::size_t i = 0; i < out.size(); i++) {
    for (std::size_t j = i + 1; j < out.size();) {
      if (dot(out[i].normal, out[j].normal) > smooth_cos &&
          adjacent(out[i].feature, out[j].feature)) {
        if (out[j].overlap > out[i].overlap) out[i] = out[j];
        out.erase(out.begin() + j);
        j = i + 1;    // the kept contact may now join others
      } else {
        j++;
      }
    }
  }
}

void MeshSurface::contacts(const Vec3 &centre, double radius, std::vector<MeshContact> &out) const
{
  resolve(centre, radius, true, out);
}

void MeshSurface::contacts_without_dedup(const Vec3 &centre, double radius,
                                         std::vector<MeshContact> &out) const
{
  resolve(centre, radius, false, out);
}

int MeshSurface::feature_vertices(const MeshFeature &f, int out[3]) const
{
  switch (f.kind) {
    case MeshFeatureKind::Face:
      for (int k = 0; k < 3; k++) out[k] = facets_[f.id].vertex[k];
      return 3;
    case MeshFeatureKind::Edge:
      out[0] = edges_[f.id].vertex[0];
      out[1] = edges_[f.id].vertex[1];
      return 2;
    case MeshFeatureKind::Vertex:
      out[0] = f.id;
      return 1;
    case MeshFeatureKind::None:
      break;
  }
  return 0;
}

bool MeshSurface::adjacent(const MeshFeature &a, const MeshFeature &b) const
{
  int va[3], vb[3];
  const int na = feature_vertices(a, va), nb = feature_vertices(b, vb);
  for (int i = 0; i < na; i++)
    for (int j = 0; j < nb; j++)
      if (va[i] == vb[j]) return true;
  return false;
}

bool assign_mesh_slots(const MeshSurface &mesh, const std::vector<MeshContact> &contacts,
                       double *slots, int nslots, std::vector<int> &slot_of_contact)
{
  const int n = static_cast<int>(contacts.size());
  if (n > nslots) return false;
  slot_of_contact.assign(n, -1);
  thread_local std::vector<char> claimed;    // (reused: this runs per atom and step)
  claimed.assign(nslots, 0);
  auto slot = [&](int s) { return slots + static_cast<std::ptrdiff_t>(s) * kMeshSlotDoubles; };
  auto feature_of = [&](int s) {
    return MeshFeature{static_cast<MeshFeatureKind>(static_cast<int>(slot(s)[0])),
                       static_cast<int>(slot(s)[1])};
  };
  auto take = [&](int i, int s) {
    slot_of_contact[i] = s;
    claimed[s] = 1;
    slot(s)[0] = static_cast<double>(static_cast<int>(contacts[i].feature.kind));
    slot(s)[1] = contacts[i].feature.id;
  };
  // the same feature as last step
  for (int i = 0; i < n; i++)
    for (int s = 0; s < nslots; s++)
      if (!claimed[s] && feature_of(s) == contacts[i].feature) {
        take(i, s);
        break;
      }
  // a contact that moved onto an adjacent feature: the one whose normal is closest
  for (int i = 0; i < n; i++) {
    if (slot_of_contact[i] >= 0) continue;
    int best = -1;
    double best_cos = -std::numeric_limits<double>::infinity();
    for (int s = 0; s < nslots; s++) {
      if (claimed[s] || slot(s)[0] == 0.0 || !mesh.adjacent(feature_of(s), contacts[i].feature))
        continue;
      const SsdemHistory h = SsdemHistory::unpack(slot(s), 2);
      const double cos = dot(h.normal, contacts[i].normal);
      if (cos > best_cos) {
        best_cos = cos;
        best = s;
      }
    }
    if (best >= 0) take(i, best);
  }
  // contacts that ended free their slots; new contacts start in free slots
  for (int s = 0; s < nslots; s++)
    if (!claimed[s]) std::fill(slot(s), slot(s) + kMeshSlotDoubles, 0.0);
  for (int i = 0; i < n; i++) {
    if (slot_of_contact[i] >= 0) continue;
    for (int s = 0; s < nslots; s++)
      if (!claimed[s]) {
        take(i, s);
        break;
      }
  }
  return true;
}

}    // namespace pkddem
