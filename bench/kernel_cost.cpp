// pkddem bench: the cost of each term of the ssdem contact law, kernel alone (no LAMMPS):
// nanoseconds per contact for each compiled variant, on contacts shaped like a dense bed's.
// Build: part of the project (target pkddem_kernel_cost); run: build/bench/pkddem_kernel_cost
#include "core/ssdem_batch.h"
#include "core/ssdem_contact.h"

#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

using namespace pkddem;

namespace {

struct Contacts {
  std::vector<SsdemSphere> p, n;
  std::vector<SsdemHistory> history;
};

Contacts make_contacts(int count)
{
  std::mt19937 rng(20120363);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Contacts c;
  c.p.resize(count);
  c.n.resize(count);
  c.history.resize(count);
  for (int k = 0; k < count; k++) {
    // 1 mm glass beads overlapping by about 1% of their radius, moving slowly and spinning
    c.p[k].x = {0, 0, 0};
    c.n[k].x = {0.00099 + 1e-6 * u(rng), 1e-5 * u(rng), 1e-5 * u(rng)};
    for (SsdemSphere *s : {&c.p[k], &c.n[k]}) {
      s->v = {1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng)};
      s->omega = {u(rng), u(rng), u(rng)};
      s->v_pred = s->v;
      s->omega_pred = s->omega;
      s->radius = 0.0005;
      s->mass = 1.3e-6;
    }
  }
  return c;
}

template <bool D, bool F, bool R, bool T> double ns_per_contact(const SsdemParams &prm)
{
  // few enough contacts to stay in cache: this measures arithmetic, not memory
  Contacts c = make_contacts(2000);
  const int reps = 2000;
  double checksum = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int rep = 0; rep < reps; rep++) {
    for (std::size_t k = 0; k < c.p.size(); k++) {
      SsdemContact out;
      if (ssdem_contact<SsdemLaw<D | F << 1 | R << 2 | T << 3>>(prm, c.p[k], c.n[k], c.history[k],
                                                             5e-6, true, out))
        checksum += out.force.x + out.torque_p.y;
    }
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() -
                                                             start).count();
  if (checksum == 1.2345) std::puts("");    // keeps the work observable
  return ns / (double(reps) * c.p.size());
}

// The same contacts through the batched law (ssdem_batch.h), listed, evaluated and written
// back the way pair_style ssdem does: particle 2k is contact k's p, 2k + 1 its n.
template <bool D, bool F, bool R, bool T> double ns_per_contact_batched(const SsdemParams &prm)
{
  Contacts c = make_contacts(2000);
  const int count = static_cast<int>(c.p.size());
  std::vector<double> v(6 * count), omega(6 * count), radius(2 * count), mass(2 * count);
  for (int k = 0; k < count; k++) {
    for (int side = 0; side < 2; side++) {
      const SsdemSphere &s = side ? c.n[k] : c.p[k];
      s.v.store(&v[3 * (2 * k + side)]);
      s.omega.store(&omega[3 * (2 * k + side)]);
      radius[2 * k + side] = s.radius;
      mass[2 * k + side] = s.mass;
    }
  }
  SsdemSphereArrays arrays;
  arrays.v = arrays.v_end = v.data();    // (v_end = v: the prediction is v itself, as above)
  arrays.omega = arrays.omega_end = omega.data();
  arrays.radius = radius.data();
  arrays.mass = mass.data();
  const SsdemTerms terms = SsdemTerms::from_index(D | F << 1 | R << 2 | T << 3);
  static SsdemBatch batch;
  const int reps = 2000;
  double checksum = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int rep = 0; rep < reps; rep++) {
    for (int k = 0; k < count; k++) {
      batch.add(c.n[k].x - c.p[k].x, 2 * k, 2 * k + 1, false, 0, k);
      if (batch.full() || k + 1 == count) {
        ssdem_batch_eval(terms, batch, arrays, &prm, c.history.data(), 5e-6, true);
        for (int l = 0; l < batch.size; l++) {
          if (F || R || T) c.history[batch.slot[l]] = batch.history(l);
          checksum += batch.force[0][l] + batch.torque_first[1][l];
        }
        batch.size = 0;
      }
    }
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() -
                                                             start).count();
  if (checksum == 1.2345) std::puts("");
  return ns / (double(reps) * count);
}

}    // namespace

int main()
{
  SsdemMaterial m;
  m.kn = 100;
  m.kt = 2.0 / 7.0 * m.kn;
  m.en = m.et = 0.8;
  m.mus = 0.5;
  m.mur = m.mut = 0.05;
  const SsdemParams prm(m);
  std::printf("ssdem kernel alone, ns per contact (best of 3)\n");
  auto best = [](auto f) {
    double b = 1e30;
    for (int k = 0; k < 3; k++) b = std::min(b, f());
    return b;
  };
  const double base = best([&] { return ns_per_contact<false, false, false, false>(prm); });
  std::printf("  normal spring only                 %6.1f\n", base);
  auto row = [&](const char *name, double ns) {
    std::printf("  %-34s %6.1f  (+%.1f)\n", name, ns, ns - base);
  };
  row("+ dashpots (en, et < 1)", best([&] { return ns_per_contact<true, false, false, false>(prm); }));
  row("+ tangential spring, friction", best([&] { return ns_per_contact<false, true, false, false>(prm); }));
  row("+ both", best([&] { return ns_per_contact<true, true, false, false>(prm); }));
  row("+ both, rolling", best([&] { return ns_per_contact<true, true, true, false>(prm); }));
  row("+ both, rolling, twisting", best([&] { return ns_per_contact<true, true, true, true>(prm); }));
  std::printf("batched (%s build, %d lanes), gathers and scatters included\n",
              ssdem_batch_build(), SsdemBatch::kLanes);
  row("normal spring only", best([&] { return ns_per_contact_batched<false, false, false, false>(prm); }));
  row("+ both", best([&] { return ns_per_contact_batched<true, true, false, false>(prm); }));
  row("+ both, rolling, twisting", best([&] { return ns_per_contact_batched<true, true, true, true>(prm); }));
  return 0;
}
