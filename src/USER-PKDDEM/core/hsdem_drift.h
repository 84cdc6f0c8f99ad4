// pkddem: the event-driven hard-sphere drift: over one drift of length dt, bodies move in straight
// lines (so a pair's collision time is the root of a quadratic) and collide with each other and
// with walls in time order. Engine-free; fix hsdem drives it, on each rank over its local and ghost
// atoms.
//
// Bodies are stored lazily: (x at the body's own time t_b, v, w, m, r); a body is moved only
// when it collides, and to dt at finish(). Pair events (i, j) and wall events (i, wall k) are
// predicted within the drift and kept in two priority queues (interior and boundary) with lazy
// invalidation: each event remembers its bodies' change counters, and is dropped when popped
// if either has changed since. Pairs are predicted with hsdem_predict; a wall by the linear
// distance for a plane that does not oscillate, else by wall_first_contact, taking only a
// contact where the sphere approaches the wall's surface (a contact it is leaving is stepped
// past; one it slides along for 60 doubling steps is given up: HSDEM has no lasting contact).
//
// Determinism across ranks. Events are ordered by (t, smaller tag, larger tag, wall index)
// (a wall event's two tags are the body's own); a pair is predicted from the lower tag's body
// to the higher's, from the two bodies' stored states only, so any rank that holds the same two
// states computes the same time bit for bit. An event is "interior" when none of its bodies is
// `shared` (held by another rank too), else "boundary".
//
// Protocol for an adapter over ranks: begin(); then repeatedly take the earliest boundary event
// over all ranks, process_interior_before(it) on each rank (true: an interior event made a new
// boundary event earlier than it, so agree on the earliest again), execute() the boundary event
// where it is known and send the changed bodies' states to the ranks that hold them, which
// set_body() them; when no boundary event is left, process_interior_before(+inf); finish().
// Single process: run_all(), or the same loop with both classes.
//
// Merges (outcome merge, or merge/escape when hsdem_should_merge): the body with the lower tag
// survives at its index as hsdem_merge of the two; the other is flagged dead and its events go
// stale. The survivor is larger and sits at the centre of mass, so it can reach bodies that were
// candidates of neither constituent: with Options::candidate_margin >= 0 it is searched again
// against every body within its new reach (and so is a body that set_body() makes larger, on a
// rank that receives a merge); otherwise it inherits the dead body's candidate pairs only. It may
// overlap a neighbour, which it then meets at once if they approach (as 'repel').
//
// Safeguards (pkdgrav's "many collisions in a short time"):
//  - a pair that has just collided, with neither body changed since, is not predicted again:
//    with straight-line motion its normal velocity is >= 0 and stays so, and a round-off
//    "approach" after en = 0 would otherwise repeat at the same instant forever;
//  - inelastic collapse: past max_pair_collisions_per_drift collisions of one pair in one drift,
//    that pair collides elastically (en = 1) for the rest of the drift (the TC model of Luding &
//    McNamara 1998: a pair that keeps colliding is in lasting contact and must not lose energy
//    in a runaway); each such collision counts as a collapse event;
//  - a hard cap on events per drift: past it the drift fails (failed(), error()) and stops
//    processing, rather than looping without end.
#ifndef PKDDEM_CORE_HSDEM_DRIFT_H
#define PKDDEM_CORE_HSDEM_DRIFT_H

#include "hard_sphere.h"
#include "hsdem_candidates.h"
#include "wall_motion.h"

#include <cstdint>
#include <queue>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

namespace pkddem {

struct HsdemEvent {
  double t;
  int i, j;    // j = -1 for wall events
  int wall;    // wall = -1 for pair events
};

struct HsdemCounts {
  long collisions = 0;         // pair bounces (collapse events included)
  long wall_collisions = 0;    // wall bounces
  long merges = 0;
  long overlaps = 0;           // overlaps found at begin()
  long collapse_events = 0;    // pair bounces made elastic by the collapse guard
};

// An overlap found at the start of a drift: a pair (wall = -1), or body i and wall `wall`
// (j = -1, tag_j = -1). depth = contact distance minus centre distance (> 0).
struct HsdemOverlap {
  int i, j, wall;
  int64_t tag_i, tag_j;
  double depth;
};

// One executed event, for fix hsdem's per-event log (Options::record).
struct HsdemRecord {
  double t;              // within the drift
  int64_t tag_i, tag_j;  // tag_j = -1 for a wall
  int wall;              // -1 for a pair
  int kind;              // 0 bounce, 1 merge, 2 wall bounce
  double speed;          // normal approach speed at impact
};

// What an executed event changed in one body, as the rank protocol sends it to the ranks that
// hold copies of it: its tag, the time, whether it merged away, its new mass, radius, velocity
// and spin, the jump of its position and its partner's tag (-1: a wall). The position goes as
// a jump (a merged body moves to the centre of mass) because a copy across a periodic face
// sits a box length away. On the wire: kSize doubles (pack, unpack).
struct HsdemBodyChange {
  int64_t tag = -1, partner_tag = -1;
  double t = 0.0;
  bool dead = false;
  double m = 0.0, r = 0.0;
  Vec3 v{}, w{}, jump{};
  static constexpr int kSize = 15;
  void pack(double *out) const;
  static HsdemBodyChange unpack(const double *in);
};

enum HsdemOutcome { kHsdemBounce = 0, kHsdemMerge = 1, kHsdemMergeEscape = 2 };
enum HsdemOverlapMode { kHsdemOverlapError = 0, kHsdemOverlapIgnore = 1,
                        kHsdemOverlapRepel = 2, kHsdemOverlapAdjust = 3 };

class HsdemDrift {
 public:
  struct Options {
    HsdemRestitution e;    // for pairs, and for walls where the wall gives no epsn / epst
    int outcome = kHsdemBounce;
    double merge_escape_f = 1.0, G = 1.0;    // for kHsdemMergeEscape (hsdem_should_merge)
    int max_pair_collisions_per_drift = 64;  // inelastic-collapse guard, see above
    long max_events_per_drift = 0;           // 0: 1000 (n + 1) + 100000
    // At begin(): 0 error (report, fail), 1 ignore (the pair, or body and wall, do not
    // collide this drift), 2 repel (treated as touching: resolved at once if approaching,
    // else nothing), 3 adjust (hsdem_separate, or moved out of the wall, then predicted).
    int overlap = kHsdemOverlapError;
    // Overlaps shallower than this fraction of the contact distance are contacts, not
    // overlaps: a pair that collided at the end of the last drift touches to round-off.
    double overlap_tolerance = 1e-8;
    // Wall contact is found (wall_first_contact) to within this fraction of the radius.
    double wall_tolerance = 1e-10;
    bool record = false;    // keep an HsdemRecord of every executed collision (records())
    // The pairs given to begin() hold every pair closer than r_i + r_j + candidate_margin,
    // every body moving at most candidate_margin / 2 in the drift (fix hsdem: the neighbor
    // skin). When >= 0, a body that grows is searched again against every body closer than
    // R + r_p + candidate_margin at that moment (a grid built at the first growth of a drift:
    // nothing is spent in a drift where nothing grows). < 0: no search (inheritance only).
    double candidate_margin = -1.0;
  };

  HsdemDrift() = default;
  explicit HsdemDrift(const Options &o) : opt_(o) {}
  void set_options(const Options &o) { opt_ = o; }
  const Options &options() const { return opt_; }

  // Starts a drift of length dt from time 0 (walls at absolute time t_wall0 + t). Pairs are
  // candidate pairs of body indices (order and duplicates do not matter). Returns false when an
  // overlap was found with overlap = error (see overlaps(), error()); nothing is processed then.
  bool begin(double dt, std::vector<HardSphere> bodies, std::vector<int64_t> tags,
             std::vector<char> shared, const std::vector<std::pair<int, int>> &pairs,
             const std::vector<WallSpec> *walls, double t_wall0);

  // Earliest pending event of that class (boundary or interior); false if none before dt.
  bool next_event(bool boundary, HsdemEvent &ev) const;
  // Whether a comes before b in the event order (t, smaller tag, larger tag, wall).
  bool before(const HsdemEvent &a, const HsdemEvent &b) const;

  // Processes interior events in time order while they come before t_limit (strictly earlier
  // times), or before the event `limit` in the full event order. Returns true if it stopped
  // because an interior event made a boundary event earlier than the limit.
  bool process_interior_before(double t_limit);
  bool process_interior_before(const HsdemEvent &limit);
  // The same, with the limit given by its order key (t, smaller tag, larger tag, wall): an
  // event another rank holds, known here only by that key.
  bool process_interior_before(double t, int64_t tag_lo, int64_t tag_hi, int wall);

  // Executes one event (boundary or interior): moves its bodies to ev.t, resolves it (bounce,
  // merge, or nothing for a wall the body no longer approaches), re-predicts their events.
  // Returns the indices of the bodies changed (a merge: the survivor, then the dead one).
  std::vector<int> execute(const HsdemEvent &ev);

  // execute(), and what it changed, for the ranks that hold copies of those bodies; `changed`
  // is set to their indices here.
  std::vector<HsdemBodyChange> execute_and_describe(const HsdemEvent &ev,
                                                    std::vector<int> &changed);
  // Body k's state as a change that another rank sent leaves this copy of it (for set_body).
  HardSphere changed_state(int k, const HsdemBodyChange &c) const;

  // All events of both classes in time order (single process). False if the drift failed.
  bool run_all();

  // Overwrites body k with a state received from another rank (its state at time t) and
  // re-predicts its events (t should not be before the events already processed here, or its
  // new events are out of time order). The collapse guard's per-pair counts stay with the rank
  // that executes the pair's events: let one rank execute each boundary pair. last_partner: the body (index here) k has just collided with, if
  // the sender says so, to keep the just-collided exclusion above; -1: none.
  void set_body(int k, const HardSphere &state, double t, int last_partner = -1);

  // Flags body k dead (merged away on another rank); its events go stale.
  void kill_body(int k);

  const HardSphere &body(int k) const { return bodies_[k]; }
  double body_time(int k) const { return tb_[k]; }
  int64_t tag(int k) const { return tags_[k]; }
  int size() const { return static_cast<int>(bodies_.size()); }
  // The bodies k's pair events are predicted with: its candidate pairs, and those a growth
  // added.
  const std::vector<int> &candidates(int k) const { return partners_[k]; }

  // Moves every live body to dt; returns the final states. Merged-away bodies are flagged in
  // dead() (the adapter deletes those atoms); their entries are left as they were.
  const std::vector<HardSphere> &finish();
  const std::vector<char> &dead() const { return dead_; }

  HsdemCounts counts() const { return counts_; }
  const std::vector<HsdemOverlap> &overlaps() const { return overlaps_; }
  const std::vector<HsdemRecord> &records() const { return records_; }
  long events() const { return events_; }
  bool failed() const { return failed_; }
  const std::string &error() const { return error_; }

 private:
  struct Key {    // the event order; i, j break ties between copies sharing tags
    double t;
    int64_t ka, kb;
    int wall, i, j;
    bool operator<(const Key &o) const;
  };
  struct Entry {
    Key key;
    uint32_t ci, cj;    // change counters of i and j when predicted
  };
  struct Later {
    bool operator()(const Entry &a, const Entry &b) const { return b.key < a.key; }
  };
  using Queue = std::priority_queue<Entry, std::vector<Entry>, Later>;

  Key key_of(const HsdemEvent &ev) const;
  bool valid(const Entry &e) const;
  bool top_valid(Queue &q) const;    // drops stale entries; false if q is empty
  bool process_interior_before_key(const Key &limit);
  void predict_pair(int a, int b);
  void predict_wall(int i, int k);
  void predict_body(int i);
  void search_grown(int k);    // candidate_margin >= 0: k grew, add every body within reach
  void push(const Key &key, int i, int j);
  void drift_to(int i, double t);
  Vec3 drifted(int i, double t) const;    // where body i is at t (not stored)
  HsdemRestitution wall_restitution(int k) const;
  static uint64_t pair_id(int i, int j);
  void fail(const std::string &why);

  Options opt_;
  double dt_ = 0.0, t_wall0_ = 0.0;
  std::vector<HardSphere> bodies_;
  std::vector<int64_t> tags_;
  std::vector<char> shared_, dead_;
  std::vector<double> tb_;
  std::vector<uint32_t> count_;
  std::vector<int> last_partner_, last_wall_;
  std::vector<std::vector<int>> partners_;
  // the growth search's grid: live bodies binned at their positions when the first body of
  // this drift grew (built then; empty until then)
  HsdemGrid growth_grid_;
  bool growth_grid_built_ = false;
  // bodies that grew after the grid was built: they moved (a merge puts the survivor at the
  // centre of mass) from where they are binned, so a search tests them one by one
  std::vector<int> grown_since_binned_;
  double rmax_ = 0.0;    // the largest radius, grown ones included
  const std::vector<WallSpec> *walls_ = nullptr;
  std::unordered_set<uint64_t> ignored_pairs_, ignored_walls_;    // overlap = ignore
  std::unordered_map<uint64_t, int> pair_collisions_;
  mutable Queue interior_, boundary_;    // mutable: lazy deletion in next_event
  bool limit_active_ = false;
  Key limit_{};
  bool boundary_before_limit_ = false;
  HsdemCounts counts_;
  std::vector<HsdemOverlap> overlaps_;
  std::vector<HsdemRecord> records_;
  long events_ = 0, max_events_ = 0;
  bool failed_ = false;
  std::string error_;
};

}    // namespace pkddem

#endif
