// pkddem: triangle meshes as one wall: facets with their topology (vertices welded,
// edges with their facets), a uniform-grid search for the facets near a sphere, a contact
// resolver that gives one contact per sphere per smooth surface, and the per-atom contact
// slots that carry each contact's history from facet to facet. Engine-free; used by fix
// wall/pkd's stl walls.
//
// The contact rule: a feature of the mesh (a facet's interior, an edge, a vertex) touches a
// sphere when its nearest point to the sphere's centre is a local minimum of the distance from
// the centre over the whole mesh surface, and lies within the sphere's radius:
//   face:   the centre projects into the facet's interior (always a local minimum);
//   edge:   the centre lies outside the face region of every facet sharing the edge,
//           (c - p).t_F <= eps, t_F the in-plane direction normal to the edge into facet F;
//   vertex: (c - v).e <= eps for every mesh edge e leaving v, and no facet at v has the
//           centre in its interior.
// The same edge or vertex found through several facets counts once. Contacts of one smooth
// patch (on features sharing a vertex, their normals less than the smooth angle apart, 30
// degrees unless set) count once, the deepest: a sphere inside a faceted cylinder touches
// two facets where they meet at a shallow concave crease, and two ring edges where a ring of
// facets meets the crease. So a flat mesh gives exactly the
// plane's contact (one, along its normal); a convex ridge one edge contact; a concave corner
// sharper than the smooth angle one contact per face. eps is round-off (1e-12 of the mesh's
// size); the face/edge and edge/vertex decisions read the same numbers, and a vertex yields
// to a face at it, so that no two of them both hold for one centre.
// The search grid lives in the mesh's own frame: a mesh that translates never rebuilds it.
#ifndef PKDDEM_CORE_MESH_SURFACE_H
#define PKDDEM_CORE_MESH_SURFACE_H

#include "ssdem_contact.h"
#include "vec3.h"

#include <array>
#include <string>
#include <vector>

namespace pkddem {

enum class MeshFeatureKind { None = 0, Face = 1, Edge = 2, Vertex = 3 };

// A feature of a mesh: a facet's interior, an edge or a (welded) vertex, by its index.
struct MeshFeature {
  MeshFeatureKind kind = MeshFeatureKind::None;
  int id = -1;
  bool operator==(const MeshFeature &o) const { return kind == o.kind && id == o.id; }
};

struct MeshContact {
  MeshFeature feature;
  int facet = -1;    // a facet the contact was found through
  Vec3 point;        // nearest point of the feature to the centre (mesh frame)
  Vec3 normal;       // unit, from point to the centre
  double distance = 0.0, overlap = 0.0;
};

class MeshSurface {
 public:
  struct Facet {
    std::array<int, 3> vertex;    // welded vertex ids
    std::array<int, 3> edge;      // edge k joins vertex[k] and vertex[(k + 1) % 3]
    Vec3 normal;                  // unit, from the facet's own vertex order
    std::array<Vec3, 3> inward;   // unit, in the facet's plane, normal to edge k, into it
  };
  struct Edge {
    std::array<int, 2> vertex;    // vertex[0] < vertex[1]
    Vec3 direction;               // unit, from vertex[0] to vertex[1]
    std::vector<std::pair<int, int>> facets;    // (facet, its local edge index)
  };

  MeshSurface() = default;
  // The mesh of `triangles` (three corners each). Corners closer than weld_fraction times the
  // mesh's bounding-box diagonal become one vertex; facets that collapse are dropped. Returns
  // "" or what is wrong (no facets left).
  std::string build(const std::vector<std::array<Vec3, 3>> &triangles,
                    double weld_fraction = 1e-7);
  // The search grid: cells of at least `reach` (the largest sphere radius expected; spheres
  // of any size are still found, more slowly) and of the facets' typical size.
  void build_grid(double reach);

  std::size_t facet_count() const { return facets_.size(); }
  std::size_t edge_count() const { return edges_.size(); }
  std::size_t vertex_count() const { return vertices_.size(); }
  const Vec3 &vertex(int v) const { return vertices_[v]; }
  const Facet &facet(int f) const { return facets_[f]; }
  const Edge &edge(int e) const { return edges_[e]; }
  double size() const { return size_; }    // bounding-box diagonal
  double tolerance() const { return eps_; }
  void set_smooth_angle(double radians) { smooth_angle_ = radians; }
  double smooth_angle() const { return smooth_angle_; }
  double grid_cell() const { return cell_; }
  std::array<int, 3> grid_dims() const { return dims_; }

  // Facets whose distance from `centre` is below `reach`, ascending: from the grid (build()
  // makes one sized by the facets alone), or by testing every facet.
  void facets_near(const Vec3 &centre, double reach, std::vector<int> &out) const;
  void facets_near_brute_force(const Vec3 &centre, double reach, std::vector<int> &out) const;
  double facet_distance(int f, const Vec3 &point) const;

  // This sphere's contacts with the mesh (mesh frame), by the rule above; `out` is cleared.
  void contacts(const Vec3 &centre, double radius, std::vector<MeshContact> &out) const;
  // The rule without deduplication: every facet's nearest feature that passes it, repeats
  // and the faces of a smooth patch included (for tests that show why they are merged).
  void contacts_without_dedup(const Vec3 &centre, double radius,
                              std::vector<MeshContact> &out) const;

  // The welded vertices of a feature (1 to 3); whether two features share one.
  int feature_vertices(const MeshFeature &f, int out[3]) const;
  bool adjacent(const MeshFeature &a, const MeshFeature &b) const;

 private:
  std::vector<Vec3> vertices_;
  std::vector<Facet> facets_;
  std::vector<Edge> edges_;
  std::vector<int> vertex_edge_start_, vertex_edges_;      // CSR: edges at each vertex
  std::vector<int> vertex_facet_start_, vertex_facets_;    // CSR: facets at each vertex
  double size_ = 0.0, eps_ = 0.0;
  double smooth_angle_ = 30.0 * 3.14159265358979323846 / 180.0;
  // the grid: cells of side cell_ from lo_, dims_ of them; CSR facet lists per cell
  Vec3 lo_{};
  double cell_ = 0.0;
  std::array<int, 3> dims_{{0, 0, 0}};
  std::vector<int> cell_start_, cell_facets_;

  // the facets of the grid cells that the box of side 2 reach about c touches, ascending
  void candidates(const Vec3 &c, double reach, std::vector<int> &out) const;
  double side(int f, int k, const Vec3 &c) const;    // (c - vertex[k]).inward[k]
  bool face_interior(int f, const Vec3 &c) const;
  bool edge_passes(int e, const Vec3 &c) const;
  bool vertex_passes(int v, const Vec3 &c) const;
  // facet f's nearest feature to c and its point
  MeshFeature nearest_feature(int f, const Vec3 &c, Vec3 &point) const;
  void resolve(const Vec3 &centre, double radius, bool dedup, std::vector<MeshContact> &out) const;
};

// Per-atom contact slots of one mesh: each slot holds its feature and the contact's history,
// kMeshSlotDoubles doubles: [kind, id, SsdemHistory...]; kind 0 is a free slot.
constexpr int kMeshSlotDoubles = 2 + SsdemHistory::size;
constexpr int kMeshSlotsPerAtom = 6;

// Gives each of this step's contacts a slot of `slots` (nslots of them): the slot of the same
// feature; else the slot of a contact that ended on a feature adjacent to it (sharing a welded
// vertex), the one whose normal is closest, which then moves to the new feature with its
// spring and age; else a free slot, cleared. Slots whose contact ended are cleared. Returns
// false (slots unchanged) when there are more contacts than slots.
bool assign_mesh_slots(const MeshSurface &mesh, const std::vector<MeshContact> &contacts,
                       double *slots, int nslots, std::vector<int> &slot_of_contact);

}    // namespace pkddem

#endif
