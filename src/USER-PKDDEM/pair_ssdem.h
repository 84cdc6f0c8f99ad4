/* pkddem: pair_style ssdem, the LAMMPS and LIGGGHTS 3.8 adapter around core/ssdem_contact.h
   (LIGGGHTS's differences: engine_compat.h and the `#if PKDDEM_LIGGGHTS` blocks). */
#ifndef LMP_PAIR_SSDEM_H
#define LMP_PAIR_SSDEM_H

#include "engine/engine_compat.h"
#include "pair.h"
#include "ssdem_state_link.h"

#include "core/contact_history_store.h"
#include "core/ssdem_batch.h"
#include "core/ssdem_contact.h"
#include "core/ssdem_contact_slots.h"

#include <memory>
#include <set>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class PairSSDEM : public Pair, public SsdemStateOwner {
 public:
  PairSSDEM(class LAMMPS *);
  ~PairSSDEM() override;
  static Pair *creator(LAMMPS *lmp) { return new PairSSDEM(lmp); }

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void write_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
#if PKDDEM_LIGGGHTS
  // LIGGGHTS 3.8's Pair: restart readers that also take the file's version (unused), no
  // ev_init, and no fmt-style error messages (FmtError, liggghts_compat.h)
  void read_restart(FILE *fp, int, int) override { read_restart(fp); }
  void read_restart_settings(FILE *fp, int, int) override { read_restart_settings(fp); }
  void read_restart(FILE *);
  void read_restart_settings(FILE *);
  void ev_init(int eflag, int vflag)
  {
    if (eflag || vflag) ev_setup(eflag, vflag);
    else evflag = vflag_fdotr = 0;
  }
  FmtError error{Pointers::error};
#else
  void read_restart(FILE *) override;
  void read_restart_settings(FILE *) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
#endif
  double memory_usage() override;

  // SsdemStateOwner: for the state fix (ssdem_state_link.h)
  Pair *owner_style() override { return this; }
  void load_history(pkddem::ContactHistoryStore &) override;
  bool save_history(pkddem::ContactHistoryStore &) override;
  int listed_nlocal() const override { return nlocal_listed; }
  bool has_newton_list() const override { return newton_list; }
  bool history_is_newer() const override { return history_dirty; }
  bool terms_need_history() const override { return terms.history(); }
  bool terms_need_prediction() const override { return terms.rates() || prediction_requested; }
  // a fix whose own contacts need predicted velocities (fix wall/pkd with damping) asks for
  // them at each init, after this style's
  void request_prediction() { prediction_requested = true; }

  // for fix wall/pkd: the material of type t with itself, the overlap alarms, and atom i's
  // state at this force evaluation (with its velocities predicted where this style predicts;
  // at a run's setup, the last step's), colliding with its rigid body's mass or its own
  const pkddem::SsdemMaterial &type_material(int t) const { return material[t * ntypes1 + t]; }
  double overlap_warn_fraction() const { return overlap_warn; }
  double overlap_error_fraction() const { return overlap_error; }
  pkddem::SsdemSphere sphere_now(int i) const;
  // the mass atom i collides with: its rigid body's, or its own
  double contact_mass_of(int i) const { return contact_mass ? contact_mass[i] : atom->rmass[i]; }

  // The timestep and speed checks (check yes; docs/pair_ssdem.md): at each run's setup and
  // after each re-neighboring (FixSsdemState), where atoms may have been inserted, resized or
  // retyped. One reduction per call; the type pairs and walls are re-checked only when a
  // type's lightest sphere got lighter or the timestep changed.
  void check_timestep() override;

  static constexpr const char *STATE_FIX_ID = "PKDDEM_SSDEM_STATE";
  // Opens pkddem's restart records of a newer layout (the pair's coefficients, fix wall/pkd's
  // wall histories): a value that no field they start with (overlap/warn, a spring) ever has
  static constexpr double RESTART_MARK = -2026.1220;

 protected:
  template <bool History, bool Rates> void eval();
  template <bool History> void flush_batch(const pkddem::SsdemSphereArrays &, bool advance);
  // what the scan of the neighbor list hands each block of pairs to
  struct BatchSink {
    PairSSDEM *pair;
    pkddem::SsdemSphereArrays spheres;
    bool advance;
    template <bool History> static void flush(void *sink, pkddem::SsdemBatch &)
    {
      auto *s = static_cast<BatchSink *>(sink);
      s->pair->flush_batch<History>(s->spheres, s->advance);
    }
  };
  void allocate();
  void overlap_alarm(int i, int j, double overlap, double radius) const;
  pkddem::SsdemSphere sphere(int i) const;
  pkddem::SsdemSphere sphere_from(int i, bool drift, bool before) const;
  template <bool Rates>
  pkddem::SsdemSphereArrays sphere_arrays(bool drift, bool before) const;
  const pkddem::SsdemHistory *history_of(int i, int j) const;
  pkddem::SsdemNeighborList neighbor_list() const;
  const std::int64_t *ids64() const;
  const std::int32_t *ids32() const;

  // settings
  double overlap_warn, overlap_error;
  int check_flag;
  int restart_format = 2;    // of the restart file being read (write_restart's layout)

  // coefficients: given per type pair (setflag), finished or mixed in init_one
  std::vector<pkddem::SsdemMaterial> material;    // (ntypes+1)^2, row-major
  std::vector<pkddem::SsdemParams> params;
  pkddem::SsdemTerms terms;
  bool prediction_requested = false;
  int ntypes1 = 0;    // ntypes + 1, the row length of the tables above
  pkddem::SsdemMaterial &material_of(int i, int j) { return material[i * ntypes1 + j]; }
  const pkddem::SsdemParams &params_of(int i, int j) const { return params[i * ntypes1 + j]; }
  std::vector<double> maxrad;    // per type, for neighbor cutoffs

  // check_timestep's record: per type the lightest sphere checked (max(): none yet), the
  // timestep checked (0: none), the type pairs and walls warned about in this run (once each),
  // whether this run's speed warning was given
  std::vector<double> checked_mass;
  double checked_dt = 0.0;
  std::set<std::string> timestep_warned;
  bool speed_warned = false;
  std::vector<double> check_local, check_global;    // its reduction's buffers

  // Atoms of rigid bodies (fix rigid, fix rigid/small) collide with their body's mass, as in
  // stock LAMMPS's granular styles: per owned and ghost atom, the body's mass or the atom's.
  class Fix *fix_rigid;
  std::vector<double> mass_rigid;
  const double *contact_mass;    // mass_rigid, or atom->rmass without rigid bodies
  void update_rigid_masses();

  // the contact loop's block of overlapping pairs (first: the owned atom)
  std::unique_ptr<pkddem::SsdemBatch> batch;
  bool build_reported = false;

  // contact history: a slot per contact of the neighbor list (core/ssdem_contact_slots.h)
  SsdemStateKeeper *fix_state;
  pkddem::SsdemContactSlots contact_slots;
  bigint slots_built_at;    // list_generation() when the slots were filled
  int nlocal_listed = 0, nall_listed = 0;    // atom counts when the slots were filled
  bool newton_list = false;    // a newton list: contacts with ghosts on one rank only
  bigint list_generation() const;    // counts neighbor-list builds
  bool history_dirty;
  mutable int overlap_warnings;
  mutable double worst_warned_overlap;
};

}    // namespace LAMMPS_NS

#endif
