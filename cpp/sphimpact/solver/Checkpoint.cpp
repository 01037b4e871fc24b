// The checkpoint of a run (SolverState.h): every part's carried state written out and read back.
// What a step reads from the last one is saved as it is; what the set-up derives from the
// reference configuration (the total-Lagrangian pair family) is derived again and then overwritten
// with the saved per-pair data; the current-configuration lists are built again from the positions
// they were built at, in the saved storage order, so they come out entry for entry the same.
#include <algorithm>
#include <cmath>
#include <memory>

#include "sphimpact/solver/Simulation.h"

namespace sphimpact {

namespace {

// Changed whenever what a checkpoint holds changes; a reader refuses any other.
constexpr std::int64_t kCheckpointFormat = 1;

const char* const kPairStateNames[] = {"hourglass_slip", "damage", "onset_length", "onset_traction", "break_length"};
static_assert(sizeof(kPairStateNames) / sizeof(kPairStateNames[0]) == static_cast<std::size_t>(PairState::Count),
              "one name per pair state");

template <class T>
void restore(std::vector<T>& into, const std::vector<T>& from) {
  // Same buffer when the size agrees (a pinned view of it stays valid).
  if (into.size() == from.size()) std::copy(from.begin(), from.end(), into.begin());
  else into = from;
}

template <int Dim>
void save_particles(const ParticleStore<Dim>& p, SolverState& s) {
  ParticleStore<Dim>& q = const_cast<ParticleStore<Dim>&>(p);  // for_each_field visits, writes nothing here
  q.for_each_field([&](const char* name, std::vector<double>& v, int) { s.put(std::string("particles/") + name, v); });
  s.put_int("particles/kind", p.kind);
  s.put_int("particles/body", p.body);
  s.put_int("particles/id", p.id);
  s.put_count("particles/next_id", p.next_id);
}

template <int Dim>
void load_particles(ParticleStore<Dim>& p, const SolverState& s) {
  const std::size_t n = p.n;
  p.for_each_field([&](const char* name, std::vector<double>& v, int c) {
    restore(v, s.real(std::string("particles/") + name, static_cast<std::size_t>(c) * n));
  });
  auto ints = [&](const char* key, auto& v) {
    const std::vector<std::int64_t>& from = s.integer(key, n);
    for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<typename std::decay_t<decltype(v)>::value_type>(from[i]);
  };
  ints("particles/kind", p.kind);
  ints("particles/body", p.body);
  ints("particles/id", p.id);
  p.next_id = s.count("particles/next_id");
}

}  // namespace

// --- PairStore: the records (reference data and f_ij) and the per-pair state ---------------------

template <int Dim>
void PairStore<Dim>::save_state(SolverState& s, const std::string& prefix) const {
  s.put(prefix + "records", records_);
  s.put(prefix + "omega_back", omega_back_);
  for (int k = 0; k < static_cast<int>(PairState::Count); ++k)
    if (!state_[k].empty()) s.put(prefix + "state/" + kPairStateNames[k], state_[k]);
}

template <int Dim>
void PairStore<Dim>::load_state(const SolverState& s, const std::string& prefix) {
  restore(records_, s.real(prefix + "records", records_.size()));
  restore(omega_back_, s.real(prefix + "omega_back", omega_back_.size()));
  for (int k = 0; k < static_cast<int>(PairState::Count); ++k) {
    const std::string key = prefix + "state/" + kPairStateNames[k];
    if (state_[k].empty() != !s.has(key))
      throw std::invalid_argument("checkpoint: pair state '" + key + "' does not match this run's set-up");
    if (!state_[k].empty()) restore(state_[k], s.real(key, pairs_));
  }
  refresh_factors();
}

// --- TotalLagrangian ---------------------------------------------------------------------------------

template <int Dim>
void TotalLagrangian<Dim>::save_state(SolverState& s) const {
  s.put_count("tl/ready", ready_ ? 1 : 0);
  if (!ready_) return;
  pairs_.save_state(s, "tl/pairs/");
  s.put("tl/ref_volume", ref_volume_);
  s.put("tl/hourglass_force", hg_force_);
  s.put("tl/hourglass_power", hg_power_);
  s.put("tl/hourglass_work", hg_work_);
  s.put("tl/fracture_work", fracture_work_);
  s.put_count("tl/broken_bonds", static_cast<std::int64_t>(n_broken_));
  s.put_count("tl/fused_steps", static_cast<std::int64_t>(n_fused_steps_));
}

template <int Dim>
void TotalLagrangian<Dim>::load_state(const SolverState& s) {
  if (!ready_) return;
  pairs_.load_state(s, "tl/pairs/");
  restore(ref_volume_, s.real("tl/ref_volume", ref_volume_.size()));
  restore(hg_force_, s.real("tl/hourglass_force", hg_force_.size()));
  restore(hg_power_, s.real("tl/hourglass_power", hg_power_.size()));
  hg_work_ = s.scalar("tl/hourglass_work");
  fracture_work_ = s.scalar("tl/fracture_work");
  n_broken_ = static_cast<std::size_t>(s.count("tl/broken_bonds"));
  n_fused_steps_ = static_cast<std::size_t>(s.count("tl/fused_steps"));
}

// --- UpdatedLagrangian -------------------------------------------------------------------------------

template <int Dim>
void UpdatedLagrangian<Dim>::save_state(SolverState& s) const {
  s.put("ul/artificial_stress_force", art_force_);
  s.put("ul/artificial_stress_power", as_power_);
  s.put("ul/volume", volume_);
  s.put("ul/artificial_stress_work", as_work_);
  s.put("ul/fracture_work", fracture_work_);
  s.put_count("ul/broken_bonds", static_cast<std::int64_t>(n_broken_));
  s.put_count("ul/bonds_started", bonds_started_ ? 1 : 0);
  s.put_count("ul/fracturing", fracturing_ ? 1 : 0);
  s.put_int("ul/bonds/id_a", bonds_.id_a);
  s.put_int("ul/bonds/id_b", bonds_.id_b);
  s.put("ul/bonds/length", bonds_.length);
  s.put("ul/bonds/damage", bonds_.damage);
  s.put("ul/bonds/onset_length", bonds_.onset_length);
  s.put("ul/bonds/onset_traction", bonds_.onset_traction);
  s.put("ul/bonds/break_length", bonds_.break_length);
}

template <int Dim>
void UpdatedLagrangian<Dim>::load_state(const SolverContext<Dim>& c, const SolverState& s) {
  const std::size_t N = c.p.n;
  restore(art_force_, s.real("ul/artificial_stress_force", art_force_.size()));
  restore(as_power_, s.real("ul/artificial_stress_power", as_power_.size()));
  restore(volume_, s.real("ul/volume", volume_.size()));
  as_work_ = s.scalar("ul/artificial_stress_work");
  fracture_work_ = s.scalar("ul/fracture_work");
  n_broken_ = static_cast<std::size_t>(s.count("ul/broken_bonds"));
  bonds_started_ = s.count("ul/bonds_started") != 0;
  fracturing_ = s.count("ul/fracturing") != 0;
  bonds_ = Bonds{};
  bonds_.id_a = s.integer("ul/bonds/id_a");
  const std::size_t B = bonds_.id_a.size();
  bonds_.id_b = s.integer("ul/bonds/id_b", B);
  bonds_.length = s.real("ul/bonds/length", B);
  bonds_.damage = s.real("ul/bonds/damage", B);
  bonds_.onset_length = s.real("ul/bonds/onset_length", B);
  bonds_.onset_traction = s.real("ul/bonds/onset_traction", B);
  bonds_.break_length = s.real("ul/bonds/break_length", B);
  for (std::size_t b = 0; b < B; ++b)
    bonds_.index.emplace(PairFactors::key(bonds_.id_a[b], bonds_.id_b[b]), static_cast<std::uint32_t>(b));
  if (fracturing_) {
    bond_changed_.assign(B, 0);
    point_indicator_.assign(N, 0.0);
    fracture_power_.assign(N, 0.0);
  }
}

// --- Simulation --------------------------------------------------------------------------------------

template <int Dim>
SolverState Simulation<Dim>::save_state() const {
  SolverState s;
  s.put_count("format", kCheckpointFormat);
  s.put_count("dim", Dim);
  s.put_count("layout/options_bytes", sizeof(SolverOptions));
  s.put_count("layout/material_bytes", sizeof(MaterialParameters));
  s.put_image("options", c_.opt);
  std::vector<std::int64_t> ranges;
  for (std::size_t b = 0; b < c_.bodies.size(); ++b) {
    const Body& body = c_.bodies[b];
    ranges.push_back(static_cast<std::int64_t>(body.begin));
    ranges.push_back(static_cast<std::int64_t>(body.end));
    s.bytes["bodies/" + std::to_string(b) + "/name"].assign(body.name.begin(), body.name.end());
    s.put_image("bodies/" + std::to_string(b) + "/material", body.material);
  }
  s.put_int("bodies/ranges", ranges);
  s.put_count("particles/count", static_cast<std::int64_t>(c_.p.n));
  save_particles(c_.p, s);
  s.put("context/tau_B", c_.tau_B);
  s.put("context/artificial_stress", c_.art_stress);
  std::vector<std::int64_t> fa, fb;
  std::vector<double> ff;
  factors_.for_each([&](std::int64_t a, std::int64_t b, double f) { fa.push_back(a); fb.push_back(b); ff.push_back(f); });
  s.put_int("factors/id_a", fa);
  s.put_int("factors/id_b", fb);
  s.put("factors/f", ff);
  s.put("run/x_at_build", x_at_build_);
  s.put("run/prescribed_power", prescribed_power_);
  s.put("run/time", time_);
  s.put("run/last_dt", last_dt_);
  s.put("run/first_dt", first_dt_);
  s.put("run/external_work", external_work_);
  s.put_count("run/steps", static_cast<std::int64_t>(n_steps_));
  s.put_count("run/rebuilds", static_cast<std::int64_t>(n_rebuilds_));
  s.put_count("run/fallbacks", static_cast<std::int64_t>(n_fallbacks_));
  s.put_count("run/reorders", static_cast<std::int64_t>(n_reorders_));
  s.put_count("run/initialised", initialised_ ? 1 : 0);
  s.put_count("run/list_valid", list_valid_ ? 1 : 0);
  tl_.save_state(s);
  ul_.save_state(s);
  return s;
}

template <int Dim>
void Simulation<Dim>::check_layout(const SolverState& s) {
  const bool same = s.count("format") == kCheckpointFormat &&
                    s.count("layout/options_bytes") == static_cast<std::int64_t>(sizeof(SolverOptions)) &&
                    s.count("layout/material_bytes") == static_cast<std::int64_t>(sizeof(MaterialParameters));
  if (!same)
    throw std::invalid_argument("checkpoint: written by another version of sphimpact (format " +
                                std::to_string(s.count("format")) + "); resume it with the version that wrote it");
  if (s.count("dim") != Dim)
    throw std::invalid_argument("checkpoint: a " + std::to_string(s.count("dim")) + "D run, this simulation is " +
                                std::to_string(Dim) + "D");
}

template <int Dim>
std::unique_ptr<Simulation<Dim>> Simulation<Dim>::from_state(const SolverState& s) {
  check_layout(s);
  auto sim = std::make_unique<Simulation<Dim>>(s.image<SolverOptions>("options"));
  const std::vector<std::int64_t>& ranges = s.integer("bodies/ranges");
  const std::vector<double>& X = s.real("particles/reference_position");
  const std::vector<std::int64_t>& kind = s.integer("particles/kind");
  const std::size_t N = static_cast<std::size_t>(s.count("particles/count"));
  for (std::size_t b = 0; 2 * b + 1 < ranges.size(); ++b) {
    const std::vector<std::uint8_t>& name = s.bytes.at("bodies/" + std::to_string(b) + "/name");
    const std::size_t begin = static_cast<std::size_t>(ranges[2 * b]), end = static_cast<std::size_t>(ranges[2 * b + 1]);
    // The body's particles as added (storage order within a body is the solver's; load_state sets it).
    std::vector<double> pos((end - begin) * Dim);
    std::vector<std::int32_t> kinds(end - begin);
    for (std::size_t k = 0; k < end - begin; ++k) {
      for (int a = 0; a < Dim; ++a) pos[k * Dim + a] = X[a * N + begin + k];
      kinds[k] = static_cast<std::int32_t>(kind[begin + k]);
    }
    sim->add_body(std::string(name.begin(), name.end()), end - begin, pos.data(), nullptr, nullptr, kinds.data(),
                 s.image<MaterialParameters>("bodies/" + std::to_string(b) + "/material"));
  }
  sim->load_state(s);
  return sim;
}

template <int Dim>
void Simulation<Dim>::load_state(const SolverState& s) {
  check_layout(s);
  const std::size_t N = c_.p.n;
  if (s.count("particles/count") != static_cast<std::int64_t>(N))
    throw std::invalid_argument("checkpoint: " + std::to_string(s.count("particles/count")) +
                                " particles, this simulation has " + std::to_string(N));
  const std::vector<std::int64_t>& ranges = s.integer("bodies/ranges", 2 * c_.bodies.size());
  for (std::size_t b = 0; b < c_.bodies.size(); ++b) {
    const std::vector<std::uint8_t>& name = s.bytes.count("bodies/" + std::to_string(b) + "/name")
                                                ? s.bytes.at("bodies/" + std::to_string(b) + "/name")
                                                : std::vector<std::uint8_t>{};
    if (std::string(name.begin(), name.end()) != c_.bodies[b].name ||
        ranges[2 * b] != static_cast<std::int64_t>(c_.bodies[b].begin) ||
        ranges[2 * b + 1] != static_cast<std::int64_t>(c_.bodies[b].end))
      throw std::invalid_argument("checkpoint: body " + std::to_string(b) + " is not this simulation's body '" +
                                  c_.bodies[b].name + "'");
  }
  const SolverOptions saved = s.image<SolverOptions>("options");
  if (saved.formulation != c_.opt.formulation || saved.spacing != c_.opt.spacing || saved.h_factor != c_.opt.h_factor ||
      saved.kernel != c_.opt.kernel)
    throw std::invalid_argument("checkpoint: written with other solver options (formulation, spacing, h_factor or kernel)");
  if (c_.p.pins > 0) throw std::runtime_error("cannot load a checkpoint while views of the particle arrays are alive");

  load_particles(c_.p, s);
  factors_ = PairFactors{};
  const std::vector<std::int64_t>& fa = s.integer("factors/id_a");
  const std::vector<std::int64_t>& fb = s.integer("factors/id_b", fa.size());
  const std::vector<double>& ff = s.real("factors/f", fa.size());
  for (std::size_t k = 0; k < fa.size(); ++k) factors_.set(fa[k], fb[k], ff[k]);
  // Total-Lagrangian: the pair family from the reference positions in the saved order (as the
  // original set-up did), then its saved records and state; the set-up's writes to the particles
  // (B0, damage outputs) are replaced by the saved ones below.
  tl_.invalidate();
  if (total_lagrangian() && s.count("tl/ready")) {
    tl_.setup(c_, factors_);
    tl_.load_state(s);
  }
  if (!total_lagrangian()) ul_.load_state(c_, s);
  x_at_build_ = s.real("run/x_at_build");
  list_valid_ = s.count("run/list_valid") != 0;
  if (list_valid_) {
    // The lists as they were built: at the positions of the last build, in this storage order.
    const std::vector<double> now = c_.p.position;
    if (!x_at_build_.empty()) restore(c_.p.position, x_at_build_);
    const double radius = c_.support_radius();
    if (!total_lagrangian()) {
      ul_.build_list(c_, radius * (1.0 + c_.opt.skin_factor));
      ul_.expand_factors(c_, factors_);
    }
    contact_.build(c_, c_.opt.skin_factor * radius, bond_lookup());
    restore(c_.p.position, now);
  }
  // The set-up and the list's expansion above write derived outputs (B0, per-particle damage, the
  // broken count): the saved values go over them, so nothing depends on those being reproduced.
  load_particles(c_.p, s);
  if (!total_lagrangian()) ul_.load_state(c_, s);
  restore(c_.tau_B, s.real("context/tau_B", c_.tau_B.size()));
  restore(c_.art_stress, s.real("context/artificial_stress", c_.art_stress.size()));
  restore(prescribed_power_, s.real("run/prescribed_power", prescribed_power_.size()));
  time_ = s.scalar("run/time");
  last_dt_ = s.scalar("run/last_dt");
  first_dt_ = s.scalar("run/first_dt");
  external_work_ = s.scalar("run/external_work");
  n_steps_ = static_cast<std::size_t>(s.count("run/steps"));
  n_rebuilds_ = static_cast<std::size_t>(s.count("run/rebuilds"));
  n_fallbacks_ = static_cast<std::size_t>(s.count("run/fallbacks"));
  n_reorders_ = static_cast<std::size_t>(s.count("run/reorders"));
  initialised_ = s.count("run/initialised") != 0;
  motion_valid_ = false;  // measured afresh: a maximum, the same whichever loop takes it
}

#define SPHIMPACT_CHECKPOINT(D)                                                         \
  template void PairStore<D>::save_state(SolverState&, const std::string&) const;      \
  template void PairStore<D>::load_state(const SolverState&, const std::string&);      \
  template void TotalLagrangian<D>::save_state(SolverState&) const;                    \
  template void TotalLagrangian<D>::load_state(const SolverState&);                    \
  template void UpdatedLagrangian<D>::save_state(SolverState&) const;                  \
  template void UpdatedLagrangian<D>::load_state(const SolverContext<D>&, const SolverState&); \
  template SolverState Simulation<D>::save_state() const;                              \
  template void Simulation<D>::check_layout(const SolverState&);                       \
  template std::unique_ptr<Simulation<D>> Simulation<D>::from_state(const SolverState&);                \
  template void Simulation<D>::load_state(const SolverState&);
SPHIMPACT_CHECKPOINT(2)
SPHIMPACT_CHECKPOINT(3)
#undef SPHIMPACT_CHECKPOINT

}  // namespace sphimpact
