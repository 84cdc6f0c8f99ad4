#include "hsdem_drift.h"

#include "wall_first_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

namespace pkddem {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Bound of how fast a wall's surface can move towards a sphere moving at v (as
// wall_first_contact bounds it): sets the first step off a contact the sphere leaves.
double wall_closing_bound(const WallSpec &wall, const Vec3 &v)
{
  const WallMotion &m = wall.motion;
  const WallGeometry &g = wall.geometry;
  double closing = norm(v) + norm(m.velocity) + std::fabs(m.osc_ampl) * 2.0 * kPi * m.osc_freq;
  if (m.ang_speed != 0.0 && turns_with_spin(g.type))
    closing += std::fabs(m.ang_speed) * (norm(g.vertex1) + norm(g.vertex2));
  return closing;
}

// Contact of a sphere centre with a wall at any distance (normal, nearest point, distance).
WallContact nearest(const WallGeometry &g, const Vec3 &x)
{
  WallContact c;
  wall_contact(g, x, std::numeric_limits<double>::infinity(), c);
  return c;
}

}    // namespace

bool HsdemDrift::Key::operator<(const Key &o) const
{
  return std::tie(t, ka, kb, wall, i, j) < std::tie(o.t, o.ka, o.kb, o.wall, o.i, o.j);
}

uint64_t HsdemDrift::pair_id(int i, int j)
{
  if (i > j) std::swap(i, j);
  return (static_cast<uint64_t>(static_cast<uint32_t>(i)) << 32) | static_cast<uint32_t>(j);
}

void HsdemDrift::fail(const std::string &why)
{
  if (!failed_) error_ = why;
  failed_ = true;
}

bool HsdemDrift::begin(double dt, std::vector<HardSphere> bodies, std::vector<int64_t> tags,
                       std::vector<char> shared, const std::vector<std::pair<int, int>> &pairs,
                       const std::vector<WallSpec> *walls, double t_wall0)
{
  const int n = static_cast<int>(bodies.size());
  dt_ = dt;
  t_wall0_ = t_wall0;
  bodies_ = std::move(bodies);
  tags_ = std::move(tags);
  shared_ = std::move(shared);
  if (static_cast<int>(tags_.size()) != n) {    // no tags: the indices
    tags_.resize(n);
    for (int k = 0; k < n; ++k) tags_[k] = k;
  }
  shared_.resize(n, 0);
  dead_.assign(n, 0);
  tb_.assign(n, 0.0);
  count_.assign(n, 0);
  last_partner_.assign(n, -1);
  last_wall_.assign(n, -1);
  walls_ = walls;
  ignored_pairs_.clear();
  ignored_walls_.clear();
  pair_collisions_.clear();
  interior_ = Queue();
  boundary_ = Queue();
  limit_active_ = boundary_before_limit_ = false;
  counts_ = HsdemCounts();
  overlaps_.clear();
  events_ = 0;
  max_events_ = opt_.max_events_per_drift > 0 ? opt_.max_events_per_drift
                                              : 1000L * (n + 1) + 100000L;
  failed_ = false;
  error_.clear();

  growth_grid_built_ = false;
  grown_since_binned_.clear();
  partners_.assign(n, {});
  for (const auto &p : pairs) {
    if (p.first == p.second || p.first < 0 || p.second < 0 || p.first >= n || p.second >= n)
      continue;
    partners_[p.first].push_back(p.second);
    partners_[p.second].push_back(p.first);
  }
  for (auto &list : partners_) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  const int nwalls = walls_ ? static_cast<int>(walls_->size()) : 0;

  // Overlaps, in tag order so that 'adjust' moves bodies the same way wherever it runs.
  for (int i = 0; i < n; ++i) {
    for (int p : partners_[i]) {
      if (p < i) continue;
      const double s = bodies_[i].r + bodies_[p].r;
      const double depth = s - norm(bodies_[p].x - bodies_[i].x);
      if (depth > opt_.overlap_tolerance * s) {
        const bool lo_first = tags_[i] < tags_[p] || (tags_[i] == tags_[p] && i < p);
        const int a = lo_first ? i : p, b = lo_first ? p : i;
        overlaps_.push_back({a, b, -1, tags_[a], tags_[b], depth});
      }
    }
    for (int k = 0; k < nwalls; ++k) {
      const WallContact c = nearest(wall_at((*walls_)[k], t_wall0_), bodies_[i].x);
      const double depth = bodies_[i].r - c.distance;
      if (depth > opt_.overlap_tolerance * bodies_[i].r)
        overlaps_.push_back({i, -1, k, tags_[i], -1, depth});
    }
  }
  std::sort(overlaps_.begin(), overlaps_.end(), [](const HsdemOverlap &a, const HsdemOverlap &b) {
    return std::tie(a.tag_i, a.tag_j, a.wall, a.i, a.j) <
           std::tie(b.tag_i, b.tag_j, b.wall, b.i, b.j);
  });
  counts_.overlaps = static_cast<long>(overlaps_.size());
  if (!overlaps_.empty()) {
    if (opt_.overlap == kHsdemOverlapError) {
      const HsdemOverlap &o = overlaps_.front();
      std::ostringstream msg;
      msg.precision(9);
      msg << overlaps_.size() << " overlap(s) at the start of the drift; first: ";
      if (o.wall < 0)
        msg << "bodies with tags " << o.tag_i << " and " << o.tag_j;
      else
        msg << "body with tag " << o.tag_i << " and wall " << o.wall;
      msg << " overlap by " << o.depth;
      fail(msg.str());
      return false;
    }
    for (const HsdemOverlap &o : overlaps_) {
      if (opt_.overlap == kHsdemOverlapIgnore) {
        if (o.wall < 0)
          ignored_pairs_.insert(pair_id(o.i, o.j));
        else
          ignored_walls_.insert(pair_id(o.i, o.wall));
      } else if (opt_.overlap == kHsdemOverlapAdjust) {
        if (o.wall < 0) {
          hsdem_separate(bodies_[o.i], bodies_[o.j]);
        } else {    // out along the wall's normal to touching
          HardSphere &s = bodies_[o.i];
          const WallContact c = nearest(wall_at((*walls_)[o.wall], t_wall0_), s.x);
          s.x += (s.r - c.distance) * c.normal;
        }
      }
      // repel: nothing here; an approaching overlapped pair is predicted at t = 0
    }
  }

  for (int i = 0; i < n; ++i) {
    for (int p : partners_[i])
      if (p > i) predict_pair(i, p);
    for (int k = 0; k < nwalls; ++k) predict_wall(i, k);
  }
  return true;
}

void HsdemDrift::push(const Key &key, int i, int j)
{
  const Entry e{key, count_[i], j >= 0 ? count_[j] : 0u};
  if (shared_[i] || (j >= 0 && shared_[j])) {
    if (limit_active_ && key < limit_) boundary_before_limit_ = true;
    boundary_.push(e);
  } else {
    interior_.push(e);
  }
}

void HsdemDrift::predict_pair(int a, int b)
{
  if (a == b || dead_[a] || dead_[b]) return;
  // canonical order: the lower tag first, so every rank computes the same bits
  if (tags_[b] < tags_[a] || (tags_[b] == tags_[a] && b < a)) std::swap(a, b);
  if (last_partner_[a] == b && last_partner_[b] == a) return;    // just collided, unchanged
  if (!ignored_pairs_.empty() && ignored_pairs_.count(pair_id(a, b))) return;
  const HardSphere &A = bodies_[a], &B = bodies_[b];
  const double t_ref = std::max(tb_[a], tb_[b]);
  const Vec3 xa = A.x + (t_ref - tb_[a]) * A.v;
  const Vec3 xb = B.x + (t_ref - tb_[b]) * B.v;
  const double tau = hsdem_predict(xb - xa, B.v - A.v, A.r + B.r, dt_ - t_ref);
  if (!(tau <= dt_)) return;    // +inf: no collision in this drift
  const double t = t_ref + tau;
  if (t > dt_) return;
  push({t, tags_[a], tags_[b], -1, a, b}, a, b);
}

void HsdemDrift::predict_wall(int i, int k)
{
  if (dead_[i]) return;
  if (!ignored_walls_.empty() && ignored_walls_.count(pair_id(i, k))) return;
  const WallSpec &W = (*walls_)[k];
  const HardSphere &s = bodies_[i];
  const double t0 = tb_[i], t_abs = t_wall0_ + t0, horizon = dt_ - t0;
  const bool just_hit = last_wall_[i] == k;    // a contact at once is the one just resolved
  double tau = -1.0;
  if (W.geometry.type == WallType::Plane && W.motion.osc_ampl == 0.0) {
    // a plane moving at constant velocity (turning about its normal does not move it): the
    // signed distance is linear in time
    const WallGeometry g = wall_at(W, t_abs);
    const double d0 = dot(s.x - g.origin, g.orient);
    const double side = d0 >= 0.0 ? 1.0 : -1.0;
    const double closing = -side * dot(s.v - W.motion.velocity, g.orient);
    if (!(closing > 0.0)) return;
    const double gap = side * d0 - s.r;
    if (gap <= 0.0) {
      if (just_hit) return;
      tau = 0.0;
    } else {
      tau = gap / closing;
    }
    if (!(tau <= horizon)) return;
  } else {
    const double tol = opt_.wall_tolerance * s.r;
    const double bound = wall_closing_bound(W, s.v);
    if (!(bound > 0.0)) return;
    double start = 0.0, step = tol / bound;
    for (int tries = 0;; ++tries) {
      if (tries == 60) return;    // sliding along the wall: no impact to resolve
      const double found = wall_first_contact(W, t_abs + start, s.x + start * s.v, s.v, s.r,
                                              horizon - start, tol);
      if (found < 0.0) return;
      const double at = start + found;
      const WallGeometry g = wall_at(W, t_abs + at);
      const WallContact c = nearest(g, s.x + at * s.v);
      const Vec3 wv = wall_velocity_at(W, g, c.point, t_abs + at);
      if (dot(s.v - wv, c.normal) < 0.0 && !(at == 0.0 && just_hit)) {
        tau = at;
        break;
      }
      // touching but not approaching: step off the contact, further each time
      start = at + step;
      step *= 2.0;
    }
  }
  const double t = t0 + tau;
  if (t > dt_) return;
  push({t, tags_[i], tags_[i], k, i, -1}, i, -1);
}

void HsdemDrift::predict_body(int i)
{
  if (dead_[i]) return;
  for (int p : partners_[i]) predict_pair(i, p);
  const int nwalls = walls_ ? static_cast<int>(walls_->size()) : 0;
  for (int k = 0; k < nwalls; ++k) predict_wall(i, k);
}

void HsdemDrift::drift_to(int i, double t)
{
  bodies_[i].x = drifted(i, t);
  tb_[i] = t;
}

Vec3 HsdemDrift::drifted(int i, double t) const
{
  // the same arithmetic as the prediction's x + (t - t_b) v
  return bodies_[i].x + (t - tb_[i]) * bodies_[i].v;
}

HsdemRestitution HsdemDrift::wall_restitution(int k) const
{
  // the wall's own epsn / epst, where its block gives them, over the options'
  SsdemMaterial base;
  base.en = opt_.e.en;
  base.et = opt_.e.et;
  (*walls_)[k].material.apply_given(base);
  HsdemRestitution e;
  e.en = base.en;
  e.et = base.et;
  return e;
}

HsdemDrift::Key HsdemDrift::key_of(const HsdemEvent &ev) const
{
  if (ev.j < 0) return {ev.t, tags_[ev.i], tags_[ev.i], ev.wall, ev.i, -1};
  int a = ev.i, b = ev.j;
  if (tags_[b] < tags_[a] || (tags_[b] == tags_[a] && b < a)) std::swap(a, b);
  return {ev.t, tags_[a], tags_[b], -1, a, b};
}

bool HsdemDrift::before(const HsdemEvent &a, const HsdemEvent &b) const
{
  return key_of(a) < key_of(b);
}

bool HsdemDrift::valid(const Entry &e) const
{
  const int i = e.key.i, j = e.key.j;
  if (dead_[i] || count_[i] != e.ci) return false;
  return j < 0 || (!dead_[j] && count_[j] == e.cj);
}

bool HsdemDrift::top_valid(Queue &q) const
{
  while (!q.empty() && !valid(q.top())) q.pop();
  return !q.empty();
}

bool HsdemDrift::next_event(bool boundary, HsdemEvent &ev) const
{
  if (failed_) return false;
  Queue &q = boundary ? boundary_ : interior_;
  if (!top_valid(q)) return false;
  const Key &k = q.top().key;
  ev = {k.t, k.i, k.j, k.wall};
  return true;
}

std::vector<int> HsdemDrift::execute(const HsdemEvent &ev)
{
  if (failed_ || ev.i < 0 || dead_[ev.i] || (ev.j >= 0 && dead_[ev.j])) return {};
  if (++events_ > max_events_) {
    std::ostringstream msg;
    msg << "more than " << max_events_ << " events in one drift (inelastic collapse, or "
        << "bodies in lasting contact): the drift was stopped. Use a smaller timestep (fewer "
        << "collisions per drift), a smaller collapse N (now " << opt_.max_pair_collisions_per_drift
        << ": a pair that collides more often in one drift turns elastic), en closer to 1, or "
        << "pair_style ssdem for dense, lasting contacts";
    fail(msg.str());
    return {};
  }
  if (ev.j < 0) {    // wall
    const int i = ev.i, k = ev.wall;
    drift_to(i, ev.t);
    HardSphere &s = bodies_[i];
    const WallSpec &W = (*walls_)[k];
    const double t_abs = t_wall0_ + ev.t;
    const WallGeometry g = wall_at(W, t_abs);
    const WallContact c = nearest(g, s.x);
    const Vec3 wv = wall_velocity_at(W, g, c.point, t_abs);
    const double approach = -dot(s.v - wv, c.normal);
    if (approach > 0.0) {
      hsdem_bounce_wall(s, c.normal, wv, wall_spin(W), wall_restitution(k));
      ++counts_.wall_collisions;
      if (opt_.record) records_.push_back({ev.t, tags_[i], -1, k, 2, approach});
    }
    // moved to ev.t either way: its events are re-predicted from the new stored state
    ++count_[i];
    last_partner_[i] = -1;
    last_wall_[i] = k;
    predict_body(i);
    return {i};
  }

  int a = ev.i, b = ev.j;
  if (tags_[b] < tags_[a] || (tags_[b] == tags_[a] && b < a)) std::swap(a, b);
  drift_to(a, ev.t);
  drift_to(b, ev.t);
  ++count_[a];
  ++count_[b];
  const Vec3 line = bodies_[b].x - bodies_[a].x;
  const double approach = -dot(bodies_[b].v - bodies_[a].v, line) / std::sqrt(norm2(line));
  const bool merge = opt_.outcome == kHsdemMerge ||
                     (opt_.outcome == kHsdemMergeEscape &&
                      hsdem_should_merge(bodies_[a], bodies_[b], opt_.G, opt_.merge_escape_f));
  if (merge) {
    // the lower tag survives at its index; the other is dead and its events go stale
    bodies_[a] = hsdem_merge(bodies_[a], bodies_[b]);
    dead_[b] = 1;
    shared_[a] = shared_[a] || shared_[b];
    if (opt_.candidate_margin >= 0.0) {
      search_grown(a);    // larger, at the centre of mass: anything within its new reach
    } else {
      // the merged body inherits the dead one's candidate pairs
      for (int p : partners_[b]) {
        if (p == a || dead_[p]) continue;
        auto &la = partners_[a];
        if (std::find(la.begin(), la.end(), p) == la.end()) {
          la.push_back(p);
          partners_[p].push_back(a);
        }
      }
    }
    last_partner_[a] = last_wall_[a] = -1;
    ++counts_.merges;
    if (opt_.record) records_.push_back({ev.t, tags_[a], tags_[b], -1, 1, approach});
    predict_body(a);
    return {a, b};
  }

  HsdemRestitution e = opt_.e;
  if (++pair_collisions_[pair_id(a, b)] > opt_.max_pair_collisions_per_drift) {
    e.en = 1.0;
    ++counts_.collapse_events;
  }
  hsdem_bounce(bodies_[a], bodies_[b], e);
  ++counts_.collisions;
  if (opt_.record) records_.push_back({ev.t, tags_[a], tags_[b], -1, 0, approach});
  last_partner_[a] = b;
  last_partner_[b] = a;
  last_wall_[a] = last_wall_[b] = -1;
  predict_body(a);
  predict_body(b);
  return {a, b};
}

bool HsdemDrift::process_interior_before_key(const Key &limit)
{
  limit_active_ = true;
  limit_ = limit;
  boundary_before_limit_ = false;
  bool stopped = false;
  while (!failed_ && top_valid(interior_)) {
    const Key k = interior_.top().key;
    if (!(k < limit)) break;
    execute({k.t, k.i, k.j, k.wall});
    if (boundary_before_limit_) {
      stopped = true;
      break;
    }
  }
  limit_active_ = false;
  return stopped;
}

bool HsdemDrift::process_interior_before(double t_limit)
{
  // the lowest key at t_limit: only strictly earlier times come before it
  constexpr int64_t kLow = std::numeric_limits<int64_t>::min();
  constexpr int kLowInt = std::numeric_limits<int>::min();
  return process_interior_before_key({t_limit, kLow, kLow, kLowInt, kLowInt, kLowInt});
}

bool HsdemDrift::process_interior_before(const HsdemEvent &limit)
{
  return process_interior_before_key(key_of(limit));
}

bool HsdemDrift::process_interior_before(double t, int64_t tag_lo, int64_t tag_hi, int wall)
{
  constexpr int kLowInt = std::numeric_limits<int>::min();
  return process_interior_before_key({t, tag_lo, tag_hi, wall, kLowInt, kLowInt});
}

bool HsdemDrift::run_all()
{
  while (!failed_) {
    const bool hi = top_valid(interior_), hb = top_valid(boundary_);
    if (!hi && !hb) break;
    const Entry &e = !hb ? interior_.top()
                         : !hi ? boundary_.top()
                               : (interior_.top().key < boundary_.top().key ? interior_.top()
                                                                            : boundary_.top());
    const Key k = e.key;
    execute({k.t, k.i, k.j, k.wall});
  }
  return !failed_;
}

void HsdemBodyChange::pack(double *out) const
{
  const double record[kSize] = {static_cast<double>(tag), t, dead ? 1.0 : 0.0, m, r,
                                v.x, v.y, v.z, w.x, w.y, w.z, jump.x, jump.y, jump.z,
                                static_cast<double>(partner_tag)};
  std::copy(record, record + kSize, out);
}

HsdemBodyChange HsdemBodyChange::unpack(const double *in)
{
  HsdemBodyChange c;
  c.tag = static_cast<int64_t>(in[0]);
  c.t = in[1];
  c.dead = in[2] != 0.0;
  c.m = in[3];
  c.r = in[4];
  c.v = {in[5], in[6], in[7]};
  c.w = {in[8], in[9], in[10]};
  c.jump = {in[11], in[12], in[13]};
  c.partner_tag = static_cast<int64_t>(in[14]);
  return c;
}

std::vector<HsdemBodyChange> HsdemDrift::execute_and_describe(const HsdemEvent &ev,
                                                              std::vector<int> &changed)
{
  const int involved[2] = {ev.i, ev.j};
  Vec3 before[2];
  for (int k = 0; k < 2; k++)
    if (involved[k] >= 0) before[k] = drifted(involved[k], ev.t);
  changed = execute(ev);
  std::vector<HsdemBodyChange> out;
  for (int b : changed) {
    const HardSphere &s = bodies_[b];
    const int partner = (b == ev.i) ? ev.j : ev.i;
    HsdemBodyChange c;
    c.tag = tags_[b];
    c.partner_tag = partner >= 0 ? tags_[partner] : -1;
    c.t = tb_[b];
    c.dead = dead_[b] != 0;
    c.m = s.m;
    c.r = s.r;
    c.v = s.v;
    c.w = s.w;
    c.jump = s.x - before[b == ev.i ? 0 : 1];
    out.push_back(c);
  }
  return out;
}

HardSphere HsdemDrift::changed_state(int k, const HsdemBodyChange &c) const
{
  HardSphere s = bodies_[k];
  s.x = drifted(k, c.t) + c.jump;
  s.v = c.v;
  s.w = c.w;
  s.m = c.m;
  s.r = c.r;
  return s;
}

void HsdemDrift::set_body(int k, const HardSphere &state, double t, int last_partner)
{
  const bool grew = state.r > bodies_[k].r;    // merged on another rank
  bodies_[k] = state;
  tb_[k] = t;
  ++count_[k];
  last_partner_[k] = last_partner;
  last_wall_[k] = -1;
  if (grew && opt_.candidate_margin >= 0.0) search_grown(k);
  predict_body(k);
}

// Body k has grown (a merge here, or one received): every live body closer than
// R_k + r_p + candidate_margin now becomes its candidate. Both move at most margin/2 for the
// rest of the drift, so no farther body can touch it before the drift ends.
void HsdemDrift::search_grown(int k)
{
  const double margin = opt_.candidate_margin;
  const double t = tb_[k];
  const int n = size();
  auto position = [&](int p) { return bodies_[p].x + (t - tb_[p]) * bodies_[p].v; };
  const bool binned_before = growth_grid_built_;
  if (!growth_grid_built_) {
    rmax_ = 0.0;
    std::vector<Vec3> at(n);
    for (int p = 0; p < n; ++p) {
      if (dead_[p]) continue;
      rmax_ = std::max(rmax_, bodies_[p].r);
      at[p] = position(p);
    }
    growth_grid_.build(at, 2.0 * rmax_ + 2.0 * margin, &dead_);
    growth_grid_built_ = true;
  }
  const HardSphere &s = bodies_[k];
  rmax_ = std::max(rmax_, s.r);
  // a body's binned position is within margin/2 of where it is now: look a margin farther
  const double look = s.r + rmax_ + 2.0 * margin;
  auto &mine = partners_[k];
  auto consider = [&](int p) {
    if (p == k || dead_[p]) return;
    const double reach = s.r + bodies_[p].r + margin;
    if (!(norm2(position(p) - s.x) < reach * reach)) return;
    if (std::find(mine.begin(), mine.end(), p) != mine.end()) return;
    mine.push_back(p);
    partners_[p].push_back(k);
  };
  growth_grid_.visit_box(s.x, look, consider);
  for (int p : grown_since_binned_) consider(p);
  if (binned_before && std::find(grown_since_binned_.begin(), grown_since_binned_.end(), k) ==
                           grown_since_binned_.end())
    grown_since_binned_.push_back(k);
}

void HsdemDrift::kill_body(int k)
{
  dead_[k] = 1;
  ++count_[k];
}

const std::vector<HardSphere> &HsdemDrift::finish()
{
  for (int i = 0; i < size(); ++i)
    if (!dead_[i]) drift_to(i, dt_);
  return bodies_;
}

}    // namespace pkddem
