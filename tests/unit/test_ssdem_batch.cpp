// The batched contact law (core/ssdem_batch.h) against the scalar one (ssdem_contact): every
// build this CPU runs, every variant of terms, both orders of a pair, new and old contacts,
// sliding and sticking, one type pair and several. They must agree bit for bit: both run the
// same IEEE operations in the same order, so any difference is a defect (a fused
// multiply-add, a reassociation, a lane read from the wrong particle or slot).
#include "core/ssdem_batch.h"
#include "core/ssdem_contact.h"
#include "kernel_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

using namespace pkddem;
using namespace pkddem::testing;

namespace {

// Particles in flat arrays, as an engine holds them; contacts between pairs of them.
struct Scene {
  int count = 0;
  std::vector<double> x, v, omega, v_end, omega_end, radius, mass;
  std::vector<SsdemHistory> slots;
  std::vector<int> first, second, param;
  std::vector<SsdemParams> table;

  SsdemSphere sphere(int i) const
  {
    SsdemSphere s;
    s.x = Vec3::load(&x[3 * i]);
    s.v = Vec3::load(&v[3 * i]);
    s.omega = Vec3::load(&omega[3 * i]);
    // the prediction the engine makes: from the drift and the last end-of-step velocities
    s.v_pred = 2.0 * s.v - Vec3::load(&v_end[3 * i]);
    s.omega_pred = 2.0 * s.omega - Vec3::load(&omega_end[3 * i]);
    s.radius = radius[i];
    s.mass = mass[i];
    return s;
  }
  SsdemSphereArrays arrays() const
  {
    SsdemSphereArrays a;
    a.v = v.data();
    a.omega = omega.data();
    a.v_end = v_end.data();
    a.omega_end = omega_end.data();
    a.radius = radius.data();
    a.mass = mass.data();
    return a;
  }
};

// Beads of about 1 mm overlapping by up to 3% of a radius, with a third of the contacts new
// (empty history) and the rest carrying a spring stretched to various fractions of the
// Coulomb limit, normals a little turned since the last step, and ages either side of tau.
// One contact in five barely overlaps, where the dashpot of a parting pair outweighs the
// spring (F_N < 0 without limit_damping). The first type pair has limit_damping, the second
// not: with two types, the clamped variants see both in one batch.
Scene make_scene(int contacts, bool several_types, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s;
  s.table = {params(100, 0.8, 0.6, 0.5, 0.05, 0.05), params(300, 0.5, 0.9, 0.3, 0.1, 0.02)};
  s.table[0].fn_min = 0.0;    // limit_damping
  s.count = 2 * contacts;
  for (int i = 0; i < s.count; i++) {
    const double r = 5e-4 * (1.0 + 0.05 * u(rng));
    Vec3 x{0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)};
    if (i % 2 == 1) {    // the partner of particle i - 1, overlapping it
      const Vec3 other = Vec3::load(&s.x[3 * (i - 1)]);
      Vec3 dir{u(rng), u(rng), u(rng)};
      dir = (1.0 / norm(dir)) * dir;
      const double depth = (i / 2) % 5 == 4 ? 1e-9 : 1.5e-5;
      x = other + (s.radius[i - 1] + r - depth * (1.0 + u(rng))) * dir;
    }
    for (double c : {x.x, x.y, x.z}) s.x.push_back(c);
    for (int k = 0; k < 3; k++) {
      s.v.push_back(0.01 * u(rng));
      s.omega.push_back(20.0 * u(rng));
      s.v_end.push_back(s.v.back() + 1e-3 * u(rng));
      s.omega_end.push_back(s.omega.back() + 2.0 * u(rng));
    }
    s.radius.push_back(r);
    s.mass.push_back(2500.0 * 4.18879 * r * r * r * (1.0 + 0.1 * u(rng)));
  }
  for (int k = 0; k < contacts; k++) {
    // either order: the law's p is the lower index, which is "second" for odd k
    const bool swap = k % 2 == 1;
    s.first.push_back(swap ? 2 * k + 1 : 2 * k);
    s.second.push_back(swap ? 2 * k : 2 * k + 1);
    s.param.push_back(several_types ? k % 2 : 0);
    SsdemHistory h;
    if (k % 3 != 0) {
      const Vec3 rho = Vec3::load(&s.x[3 * (2 * k + 1)]) - Vec3::load(&s.x[3 * (2 * k)]);
      Vec3 n = (1.0 / norm(rho)) * rho + Vec3{1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng)};
      h.normal = (1.0 / norm(n)) * n;
      Vec3 t{u(rng), u(rng), u(rng)};
      t = t - dot(t, h.normal) * h.normal;
      // from well inside the Coulomb limit to well beyond it
      h.spring = (1e-5 * (0.1 + 2.0 * (k % 7) / 6.0) / norm(t)) * t;
      h.age = 2.5e-4 * (0.5 + (k % 5) / 2.0);
      h.sqrt_reduced_mass = std::sqrt(reduced_mass(s.mass[2 * k], s.mass[2 * k + 1]));
      h.slipping = k % 4 == 0 ? 1.0 : 0.0;
    }
    s.slots.push_back(h);
  }
  return s;
}

void expect_same(const Vec3 &a, const Vec3 &b, const char *what, int k)
{
  EXPECT_EQ(a.x, b.x) << what << ", contact " << k;
  EXPECT_EQ(a.y, b.y) << what << ", contact " << k;
  EXPECT_EQ(a.z, b.z) << what << ", contact " << k;
}

// Runs the batch over the scene in blocks (the last one partial) and compares every lane with
// the scalar law on the same contact.
void check_against_scalar(const Scene &scene, int terms_index, bool update)
{
  const SsdemTerms terms = SsdemTerms::from_index(terms_index);
  const int contacts = static_cast<int>(scene.first.size());
  SsdemBatch batch;
  for (int start = 0; start < contacts; start += SsdemBatch::kLanes) {
    batch.size = 0;
    const int end = std::min(contacts, start + SsdemBatch::kLanes);
    for (int k = start; k < end; k++) {
      const int i = scene.first[k], j = scene.second[k];
      const Vec3 rho = Vec3::load(&scene.x[3 * j]) - Vec3::load(&scene.x[3 * i]);
      batch.add(rho, i, j, j < i, scene.param[k], k);
    }
    ssdem_batch_eval(terms, batch, scene.arrays(), scene.table.data(), scene.slots.data(), 5e-6,
                     update);
    for (int k = start; k < end; k++) {
      const int lane = k - start;
      const bool swap = scene.second[k] < scene.first[k];
      const int p = swap ? scene.second[k] : scene.first[k];
      const int n = swap ? scene.first[k] : scene.second[k];
      SsdemHistory h = scene.slots[k];
      SsdemContact c;
      ASSERT_TRUE(ssdem_contact_dynamic(terms, scene.table[scene.param[k]], scene.sphere(p),
                                        scene.sphere(n), h, 5e-6, update, c));
      // (the batch leaves each pair in the law's order, p first, and its results are p's)
      EXPECT_EQ(batch.first[lane], p) << k;
      EXPECT_EQ(batch.second[lane], n) << k;
      EXPECT_EQ(batch.second_is_p[lane], 0) << k;
      expect_same(pkddem::lane(batch.rho, lane),
                  Vec3::load(&scene.x[3 * n]) - Vec3::load(&scene.x[3 * p]), "rho", k);
      expect_same(batch.force_on_first(lane), c.force, "force", k);
      expect_same(batch.torque_on_first(lane), c.torque_p, "torque", k);
      expect_same(batch.torque_on_second(lane), c.torque_n, "torque", k);
      EXPECT_EQ(batch.overlap[lane], c.overlap) << k;
      EXPECT_EQ(batch.energy[lane], c.energy) << k;
      if (terms.history() && update) {
        const SsdemHistory b = batch.history(lane);
        expect_same(b.spring, h.spring, "spring", k);
        expect_same(b.normal, h.normal, "normal", k);
        EXPECT_EQ(b.age, h.age) << k;
        EXPECT_EQ(b.slipping, h.slipping) << k;
        // (variants without rates keep no reduced mass)
        if (terms.damping || terms.rolling || terms.twisting) {
          EXPECT_EQ(b.sqrt_reduced_mass, h.sqrt_reduced_mass) << k;
        }
      }
    }
  }
}

}    // namespace

TEST(SsdemBatch, EveryBuildAndVariantEqualsTheScalarLawBitForBit)
{
  const std::string initial = ssdem_batch_build();
  const std::vector<std::string> builds = ssdem_batch_builds();
  ASSERT_FALSE(builds.empty());
  EXPECT_EQ(builds.front(), "generic");
  // 100 contacts: three full batches and a partial one
  const Scene one_type = make_scene(100, false, 11), two_types = make_scene(100, true, 12);
  for (const std::string &build : builds) {
    ASSERT_TRUE(use_ssdem_batch_build(build));
    EXPECT_EQ(build, ssdem_batch_build());
    for (int index = 0; index < SsdemTerms::kVariants; index++) {
      for (bool update : {true, false}) {
        SCOPED_TRACE(build + ", terms " + std::to_string(index) + (update ? "" : ", setup"));
        check_against_scalar(one_type, index, update);
        check_against_scalar(two_types, index, update);
      }
    }
  }
  EXPECT_FALSE(use_ssdem_batch_build("no-such-build"));
  EXPECT_TRUE(use_ssdem_batch_build(initial));
}

TEST(SsdemBatch, SceneCoversSlidingStickingAndNewContacts)
{
  // the comparison above means something only if the scene has each kind of contact
  const Scene scene = make_scene(100, false, 11);
  int fresh = 0, sliding = 0, sticking = 0;
  for (int k = 0; k < 100; k++) {
    SsdemHistory h = scene.slots[k];
    SsdemContact c;
    const int p = std::min(scene.first[k], scene.second[k]);
    const int n = std::max(scene.first[k], scene.second[k]);
    const bool old = h.in_contact();
    ASSERT_TRUE(ssdem_contact_dynamic(SsdemTerms::from_index(15), scene.table[0], scene.sphere(p),
                                      scene.sphere(n), h, 5e-6, true, c));
    if (!old) fresh++;
    else if (h.slipping != 0.0) sliding++;
    else sticking++;
  }
  EXPECT_GT(fresh, 10);
  EXPECT_GT(sliding, 10);
  EXPECT_GT(sticking, 10);
  // and the clamp acts on some: tensile without it, zero with it (both types: the second's
  // pairs, without limit_damping, stay tensile in the clamped variant)
  SsdemTerms clamped = SsdemTerms::from_index(15);
  clamped.limit_damping = true;
  int tensile = 0, clamped_to_zero = 0;
  const Scene two = make_scene(100, true, 12);
  for (int k = 0; k < 100; k++) {
    const int p = std::min(two.first[k], two.second[k]);
    const int n = std::max(two.first[k], two.second[k]);
    SsdemHistory h1 = two.slots[k], h2 = two.slots[k];
    SsdemContact free_law, with_clamp;
    ASSERT_TRUE(ssdem_contact_dynamic(SsdemTerms::from_index(15), two.table[two.param[k]],
                                      two.sphere(p), two.sphere(n), h1, 5e-6, true, free_law));
    ASSERT_TRUE(ssdem_contact_dynamic(clamped, two.table[two.param[k]], two.sphere(p),
                                      two.sphere(n), h2, 5e-6, true, with_clamp));
    if (free_law.normal_force < 0.0) {
      tensile++;
      if (with_clamp.normal_force == 0.0) clamped_to_zero++;
      EXPECT_EQ(with_clamp.normal_force, two.param[k] == 0 ? 0.0 : free_law.normal_force) << k;
    }
  }
  EXPECT_GT(tensile, 4);
  EXPECT_GT(clamped_to_zero, 2);
  EXPECT_LT(clamped_to_zero, tensile);
}

/* ----------------------------------------------------------------------
   the scan of a neighbor list (ssdem_batch_scan), against the plain definition
------------------------------------------------------------------------- */

namespace {

// Beads in a box with a half neighbor list (pairs within the contact distance plus a skin,
// in a shuffled order, lists of every length from 0 to about 20, each entry with LAMMPS's
// special-bond bits set above the index), shuffled IDs, three types, and a history whose
// touching flags say some pairs touched at the last scan: some still touch, others have
// separated. The contacts hold slots in a shuffled order; some entries that do not touch have
// one from an earlier contact, the others none yet.
struct ListScene {
  int count = 0;
  std::vector<double> x, radius;
  std::vector<int> type;
  std::vector<std::int64_t> id64;
  std::vector<std::int32_t> id32;
  std::vector<int> ilist, numneigh, first_entry, slot_of;
  std::vector<std::vector<int>> neighbors;
  std::vector<int *> firstneigh;
  std::vector<unsigned char> touching;
  std::vector<SsdemHistory> slots;
  int slots_used = 0;
  static constexpr int kIndexMask = 0x1FFFFFFF;

  SsdemNeighborList list()
  {
    SsdemNeighborList l;
    l.inum = static_cast<int>(ilist.size());
    l.ilist = ilist.data();
    l.numneigh = numneigh.data();
    l.firstneigh = firstneigh.data();
    l.index_mask = kIndexMask;
    return l;
  }
  SsdemScanArrays arrays(bool wide_ids, bool history)
  {
    SsdemScanArrays a;
    a.x = x.data();
    a.radius = radius.data();
    a.type = type.data();
    a.type_row = 4;
    if (wide_ids)
      a.id64 = id64.data();
    else
      a.id32 = id32.data();
    if (history) {
      a.first_entry = first_entry.data();
      a.touching = touching.data();
      a.slot_of = slot_of.data();
      a.slots = slots.data();
      a.slots_used = &slots_used;
    }
    return a;
  }
};

ListScene make_list_scene(unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ListScene s;
  s.count = 600;
  const double box = 6e-3;    // about 12 bead diameters
  for (int i = 0; i < s.count; i++) {
    for (int k = 0; k < 3; k++) s.x.push_back(box * u(rng));
    s.radius.push_back(5e-4 * (0.8 + 0.4 * u(rng)));
    s.type.push_back(1 + static_cast<int>(3 * u(rng)));
  }
  std::vector<std::int64_t> ids(s.count);
  for (int i = 0; i < s.count; i++) ids[i] = 5000000000LL + 7 * i;
  std::shuffle(ids.begin(), ids.end(), rng);
  s.id64 = ids;
  for (std::int64_t id : ids) s.id32.push_back(static_cast<std::int32_t>(id - 4999990000LL));
  s.neighbors.resize(s.count);
  for (int i = 0; i < s.count; i++) {
    for (int j = i + 1; j < s.count; j++) {
      double rsq = 0.0;
      for (int k = 0; k < 3; k++) {
        const double d = s.x[3 * j + k] - s.x[3 * i + k];
        rsq += d * d;
      }
      const double cut = s.radius[i] + s.radius[j] + 2e-4;
      if (rsq < cut * cut && s.neighbors[i].size() < 22) s.neighbors[i].push_back(j | (1 << 30));
    }
    std::shuffle(s.neighbors[i].begin(), s.neighbors[i].end(), rng);
  }
  // the list in a shuffled order of first particles
  for (int i = 0; i < s.count; i++) s.ilist.push_back(i);
  std::shuffle(s.ilist.begin(), s.ilist.end(), rng);
  s.numneigh.resize(s.count);
  s.firstneigh.resize(s.count);
  int entries = 0;
  for (int ii = 0; ii < s.count; ii++) {
    const int i = s.ilist[ii];
    s.numneigh[i] = static_cast<int>(s.neighbors[i].size());
    s.firstneigh[i] = s.neighbors[i].data();
    s.first_entry.push_back(entries);
    // (each particle's entries a whole group: the padding, flag 0 and no slot, stays so)
    entries += ssdem_scan_entries(s.numneigh[i]);
  }
  s.touching.assign(entries, 0);
  s.slot_of.assign(entries, -1);
  // stale values past slots_used: the scan must empty a slot it gives
  s.slots.resize(entries);
  for (SsdemHistory &h : s.slots) {
    h.age = -1.0;
    h.normal = {1.0, 0.0, 0.0};
  }
  std::vector<int> holders;
  for (int ii = 0; ii < s.count; ii++) {
    for (int jj = 0; jj < s.numneigh[s.ilist[ii]]; jj++) {
      const int k = s.first_entry[ii] + jj;
      s.touching[k] = u(rng) < 0.4 ? 1 : 0;
      if (s.touching[k] || u(rng) < 0.2) holders.push_back(k);
    }
  }
  std::shuffle(holders.begin(), holders.end(), rng);
  for (int k : holders) {
    s.slot_of[k] = s.slots_used++;
    s.slots[s.slot_of[k]] = SsdemHistory();
    if (s.touching[k]) {
      s.slots[s.slot_of[k]].normal = {0.0, 0.0, 1.0};
      s.slots[s.slot_of[k]].age = 1.0 + k;
    }
  }
  return s;
}

struct Listed {
  int first, second, second_is_p, param, slot;
  double rho[3];
};

struct Recorder {
  std::vector<Listed> pairs;
  std::vector<int> block_sizes;
  static void sink(void *self, SsdemBatch &b)
  {
    auto *r = static_cast<Recorder *>(self);
    r->block_sizes.push_back(b.size);
    for (int k = 0; k < b.size; k++)
      r->pairs.push_back({b.first[k], b.second[k], b.second_is_p[k], b.param[k], b.slot[k],
                          {b.rho[0][k], b.rho[1][k], b.rho[2][k]}});
  }
};

}    // namespace

TEST(SsdemBatch, EveryBuildScansTheNeighborListAsDefined)
{
  const std::string initial = ssdem_batch_build();
  for (const std::string &build : ssdem_batch_builds()) {
    ASSERT_TRUE(use_ssdem_batch_build(build));
    for (bool wide_ids : {false, true}) {
      for (bool history : {true, false}) {
        for (bool one_type : {false, true}) {
          SCOPED_TRACE(build + (wide_ids ? ", 64-bit IDs" : ", 32-bit IDs") +
                       (history ? ", history" : ", no history") + (one_type ? ", one type" : ""));
          ListScene s = make_list_scene(21);
          // (one type: every particle type 2, and the scan told so, which then reads no types)
          if (one_type) std::fill(s.type.begin(), s.type.end(), 2);
          const std::vector<unsigned char> touching_before = s.touching;
          const std::vector<int> slot_before = s.slot_of;

          // the definition: every pair of the list in order, kept where the spheres overlap;
          // a first contact takes the next free slot
          std::vector<Listed> expected;
          std::vector<unsigned char> touching_after(s.touching.size());
          std::vector<int> slot_after = s.slot_of;
          int ended = 0, used = s.slots_used, fresh = 0;
          for (int ii = 0; ii < s.count; ii++) {
            const int i = s.ilist[ii];
            for (int jj = 0; jj < s.numneigh[i]; jj++) {
              const int j = s.firstneigh[i][jj] & ListScene::kIndexMask;
              const double d[3] = {s.x[3 * j] - s.x[3 * i], s.x[3 * j + 1] - s.x[3 * i + 1],
                                   s.x[3 * j + 2] - s.x[3 * i + 2]};
              const double radsum = s.radius[i] + s.radius[j];
              const bool touch = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < radsum * radsum;
              int slot = jj;
              if (history) {
                const int entry = s.first_entry[ii] + jj;
                touching_after[entry] = touch;
                ended += touching_before[entry] && !touch;
                if (touch && slot_after[entry] < 0) {
                  slot_after[entry] = used++;
                  fresh++;
                }
                slot = slot_after[entry];
              }
              if (touch)
                expected.push_back({i, j, s.id64[j] < s.id64[i] ? 1 : 0,
                                    4 * s.type[i] + s.type[j], slot, {d[0], d[1], d[2]}});
            }
          }

          Recorder r;
          const SsdemNeighborList list = s.list();
          SsdemBatch batch;
          SsdemScanArrays arrays = s.arrays(wide_ids, history);
          if (one_type) arrays.one_param = 4 * 2 + 2;
          ssdem_batch_scan(list, arrays, batch, &Recorder::sink, &r);

          ASSERT_GT(expected.size(), 3u * SsdemBatch::kLanes);    // several blocks
          ASSERT_EQ(r.pairs.size(), expected.size());
          for (size_t k = 0; k < expected.size(); k++) {
            const Listed &a = r.pairs[k], &e = expected[k];
            EXPECT_EQ(a.first, e.first) << k;
            EXPECT_EQ(a.second, e.second) << k;
            EXPECT_EQ(a.second_is_p, e.second_is_p) << k;
            EXPECT_EQ(a.param, e.param) << k;
            EXPECT_EQ(a.slot, e.slot) << k;
            for (int c = 0; c < 3; c++) EXPECT_EQ(a.rho[c], e.rho[c]) << k;
          }
          // every block but the last is kLanes long (whole vectors: no lane padded), the last
          // no longer
          for (size_t n = 0; n < r.block_sizes.size(); n++) {
            EXPECT_LE(r.block_sizes[n], SsdemBatch::kLanes);
            if (n + 1 < r.block_sizes.size()) {
              EXPECT_EQ(r.block_sizes[n], SsdemBatch::kLanes);
            }
            EXPECT_GT(r.block_sizes[n], 0);
          }
          EXPECT_EQ(batch.size, 0);
          if (history) {
            EXPECT_EQ(s.touching, touching_after);
            EXPECT_EQ(s.slot_of, slot_after);
            EXPECT_EQ(s.slots_used, used);
            // ended contacts lose their history, new ones start empty, the others keep theirs
            ASSERT_GT(ended, 20);
            ASSERT_GT(fresh, 20);
            for (size_t k = 0; k < s.touching.size(); k++) {
              if (slot_after[k] < 0) continue;
              const SsdemHistory &h = s.slots[slot_after[k]];
              if (touching_before[k] && !touching_after[k]) {
                EXPECT_FALSE(h.in_contact()) << "entry " << k;
              } else if (touching_before[k]) {
                EXPECT_EQ(h.age, 1.0 + k) << "entry " << k;
              } else if (touching_after[k] && slot_before[k] < 0) {
                EXPECT_FALSE(h.in_contact()) << "entry " << k;
                EXPECT_EQ(h.age, 0.0) << "entry " << k;
              }
            }
          } else {
            EXPECT_EQ(s.touching, touching_before);
            EXPECT_EQ(s.slot_of, slot_before);
          }
        }
      }
    }
  }
  EXPECT_TRUE(use_ssdem_batch_build(initial));
}

// The packed history (core/ssdem_types.h, kSsdemHistoryValues) is the layout that restart files
// and fix wall/pkd's per-atom records hold, written by earlier builds: spring, normal, age,
// sqrt_reduced_mass, slipping. A round trip through one build would not see two values swap.
static SsdemHistory numbered_history()    // value i of the packed form is i + 1
{
  SsdemHistory h;
  h.spring = {1.0, 2.0, 3.0};
  h.normal = {4.0, 5.0, 6.0};
  h.age = 7.0;
  h.sqrt_reduced_mass = 8.0;
  h.slipping = 9.0;
  return h;
}

TEST(SsdemHistory, PacksInTheOrderOfRestartFiles)
{
  ASSERT_EQ(SsdemHistory::size, 9);
  double packed[SsdemHistory::size];
  numbered_history().pack(packed);
  for (int i = 0; i < SsdemHistory::size; i++) EXPECT_EQ(packed[i], i + 1.0) << "value " << i;
  // and back, from the start of a buffer and from an index into one (a mesh slot's)
  double record[2 + SsdemHistory::size] = {-1.0, -2.0};
  std::copy(packed, packed + SsdemHistory::size, record + 2);
  for (const SsdemHistory &h : {SsdemHistory::unpack(packed), SsdemHistory::unpack(record, 2)}) {
    double again[SsdemHistory::size];
    h.pack(again);
    for (int i = 0; i < SsdemHistory::size; i++) EXPECT_EQ(again[i], i + 1.0) << "value " << i;
    EXPECT_EQ(h.age, 7.0);
    EXPECT_EQ(h.slipping, 9.0);
  }
}

// The block loop reads the slots (SsdemHistory in memory) as flat doubles in the packed order.
TEST(SsdemHistory, LiesInMemoryAsPacked)
{
  const SsdemHistory h = numbered_history();
  const char *base = reinterpret_cast<const char *>(&h);
  ssdem_history_each([&](auto i) {
    const auto &value = ssdem_history_value_at<i>;
    EXPECT_EQ(reinterpret_cast<const char *>(&(h.*value.member)) - base,
              static_cast<std::ptrdiff_t>(ssdem_history_offset<i> * sizeof(double)))
        << value.name;
  });
  const double *flat = reinterpret_cast<const double *>(&h);
  for (int i = 0; i < SsdemHistory::size; i++) EXPECT_EQ(flat[i], i + 1.0) << "value " << i;
}

// A fresh slot, and a cleared record, are zeros (fix wall/pkd and the mesh slots start as zeros).
TEST(SsdemHistory, FreshIsZeros)
{
  double packed[SsdemHistory::size];
  SsdemHistory().pack(packed);
  for (int i = 0; i < SsdemHistory::size; i++) EXPECT_EQ(packed[i], 0.0) << "value " << i;
  numbered_history().pack(packed);
  SsdemHistory::clear(packed);
  for (int i = 0; i < SsdemHistory::size; i++) EXPECT_EQ(packed[i], 0.0) << "value " << i;
  EXPECT_FALSE(SsdemHistory().in_contact());
}

// The batch's lanes hold lane k's history at history_lanes[i][k], i its place in the packed form.
TEST(SsdemHistory, BatchLanesInPackedOrder)
{
  SsdemBatch batch;
  const int k = 5;
  batch.set_history(k, numbered_history());
  for (int i = 0; i < SsdemHistory::size; i++)
    EXPECT_EQ(batch.history_lanes[i][k], i + 1.0) << "value " << i;
  double packed[SsdemHistory::size];
  batch.history(k).pack(packed);
  for (int i = 0; i < SsdemHistory::size; i++) EXPECT_EQ(packed[i], i + 1.0) << "value " << i;
}
