// The checkpoint of a run (SolverState.h): every part's carried state written out and read back.
// What a step reads from the last one is saved as it is; what the set-up derives from the
// reference configuration (the total-Lagrangian pair family) is derived again and then overwritten
// with the saved per-pair data; the current-configuration lists are built again from the positions
// they were built at, in the saved storage order, so they come out entry for entry the same.
#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>

#include "sphimpact/solver/Simulation.h"

namespace sphimpact {

namespace {

// Changed whenever what a checkpoint holds changes; a reader refuses any other. 2: the schemes and
// the bonds save their own state (the bonds under tl/bonds/ or ul/bonds/); 3: nonlocal radius; 4: friction
// and gravity; 5: failed points; 6: the particles' own spacing (graded bodies); 7: moving walls.
constexpr std::int64_t kCheckpointFormat = 7;

// A parameter struct by name, member by member (its for_each_field): a reader of another layout
// finds a name missing, of another type or shape, and says which, instead of misreading bytes.
template <class T>
void put_fields(SolverState& s, const std::string& prefix, const T& value) {
  T copy = value;
  copy.for_each_field([&](const char* name, auto& x) {
    using X = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<X, double>) s.put(prefix + name, x);
    else s.put_count(prefix + name, static_cast<std::int64_t>(x));
  });
}

template <class T>
T get_fields(const SolverState& s, const std::string& prefix) {
  T value;
  value.for_each_field([&](const char* name, auto& x) {
    using X = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<X, double>) x = s.scalar(prefix + name);
    else x = static_cast<X>(s.count(prefix + name));
  });
  return value;
}

// The solver options by name, one entry per row of option_table() (choices by their index).
void put_options(SolverState& s, const SolverOptions& o) {
  for (const OptionInfo& row : option_table()) {
    const std::string key = std::string("options/") + row.name;
    switch (row.type) {
      case OptionInfo::Type::Real: s.put(key, o.*row.real); break;
      case OptionInfo::Type::Integer: s.put_count(key, o.*row.integer); break;
      case OptionInfo::Type::Flag: s.put_count(key, (o.*row.flag) ? 1 : 0); break;
      case OptionInfo::Type::Choice: s.put_count(key, row.get_index(o)); break;
    }
  }
}

SolverOptions get_options(const SolverState& s) {
  SolverOptions o;
  for (const OptionInfo& row : option_table()) {
    const std::string key = std::string("options/") + row.name;
    switch (row.type) {
      case OptionInfo::Type::Real: o.*row.real = s.scalar(key); break;
      case OptionInfo::Type::Integer: o.*row.integer = static_cast<int>(s.count(key)); break;
      case OptionInfo::Type::Flag: o.*row.flag = s.count(key) != 0; break;
      case OptionInfo::Type::Choice: row.set_index(o, static_cast<int>(s.count(key))); break;
    }
  }
  return o;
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
    detail::restore(v, s.real(std::string("particles/") + name, static_cast<std::size_t>(c) * n));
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

// --- Simulation --------------------------------------------------------------------------------------

template <int Dim>
SolverState Simulation<Dim>::save_state() const {
  SolverState s;
  s.put_count("format", kCheckpointFormat);
  s.put_count("dim", Dim);
  put_options(s, c_.opt);
  std::vector<std::int64_t> ranges;
  for (std::size_t b = 0; b < c_.bodies.size(); ++b) {
    const Body& body = c_.bodies[b];
    ranges.push_back(static_cast<std::int64_t>(body.begin));
    ranges.push_back(static_cast<std::int64_t>(body.end));
    s.bytes["bodies/" + std::to_string(b) + "/name"].assign(body.name.begin(), body.name.end());
    put_fields(s, "bodies/" + std::to_string(b) + "/material/", body.material);
  }
  s.put_int("bodies/ranges", ranges);
  s.put_count("particles/count", static_cast<std::int64_t>(c_.p.n));
  save_particles(c_.p, s);
  s.put("context/tau_B", c_.tau_B);
  s.put("context/artificial_stress", c_.art_stress);
  s.put("context/viscosity_factor", c_.visc_factor);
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
  s.put("run/gravity_work", gravity_work_);
  s.put("contact/friction_force", contact_.friction_force());
  s.put("contact/friction_work", contact_.friction_work());
  s.put("contact/wall_drag", contact_.wall_drag());
  s.put("contact/wall_work", contact_.wall_work());
  std::vector<double> wall_motion;  // per wall its velocity, then its shift, then when it lay where given, its mass
  for (const RigidWall& w : contact_.walls())
    for (int a = 0; a < Dim; ++a) wall_motion.push_back(w.velocity[a]);
  for (const RigidWall& w : contact_.walls())
    for (int a = 0; a < Dim; ++a) wall_motion.push_back(w.shift[a]);
  for (const RigidWall& w : contact_.walls()) wall_motion.push_back(w.given_time);
  for (const RigidWall& w : contact_.walls()) wall_motion.push_back(w.mass);
  s.put("contact/wall_motion", wall_motion);
  std::vector<double> planes;
  for (const RigidWall& w : contact_.walls())
    for (int a = 0; a < Dim; ++a) planes.push_back(w.point[a]);
  for (const RigidWall& w : contact_.walls())
    for (int a = 0; a < Dim; ++a) planes.push_back(w.normal[a]);
  s.put("contact/planes", planes);  // every wall's (a surface's unused)
  std::vector<std::int64_t> wall_surface;
  for (const RigidWall& w : contact_.walls()) wall_surface.push_back(w.surface);
  s.put_int("contact/wall_surface", wall_surface);
  for (std::size_t k = 0; k < contact_.surfaces().size(); ++k) {
    s.put("contact/surface/" + std::to_string(k) + "/vertices", contact_.surfaces()[k].vertices());
    s.put_int("contact/surface/" + std::to_string(k) + "/faces", contact_.surfaces()[k].faces());
  }
  s.put("contact/wall_reaction", contact_.reactions());
  s.put("contact/wall_impulse", contact_.impulses());
  s.put_count("run/steps", static_cast<std::int64_t>(n_steps_));
  s.put_count("run/rebuilds", static_cast<std::int64_t>(n_rebuilds_));
  s.put_count("run/reorders", static_cast<std::int64_t>(n_reorders_));
  s.put_count("run/initialised", initialised_ ? 1 : 0);
  s.put_count("run/list_valid", list_valid_ ? 1 : 0);
  const std::string scheme = with_scheme([](const auto& sc) { return std::decay_t<decltype(sc)>::kName; });
  s.bytes["scheme"].assign(scheme.begin(), scheme.end());
  with_scheme([&](const auto& sc) { sc.save_state(s); });
  return s;
}

template <int Dim>
void Simulation<Dim>::check_layout(const SolverState& s) {
  // Every later field is read by name with its type and length checked (SolverState): a missing or
  // reshaped one is named. The format number covers what the fields mean.
  if (s.count("format") != kCheckpointFormat)
    throw std::invalid_argument("checkpoint: written by another version of sphimpact (format " +
                                std::to_string(s.count("format")) + "); resume it with the version that wrote it");
  if (s.count("dim") != Dim)
    throw std::invalid_argument("checkpoint: a " + std::to_string(s.count("dim")) + "D run, this simulation is " +
                                std::to_string(Dim) + "D");
}

template <int Dim>
std::unique_ptr<Simulation<Dim>> Simulation<Dim>::from_state(const SolverState& s) {
  check_layout(s);
  auto sim = std::make_unique<Simulation<Dim>>(get_options(s));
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
                 get_fields<MaterialParameters>(s, "bodies/" + std::to_string(b) + "/material/"));
  }
  // The walls in the order they were added: planes (points, then normals) and surfaces.
  const std::vector<double>& planes = s.real("contact/planes");
  const std::vector<std::int64_t>& wall_surface = s.integer("contact/wall_surface");
  const std::size_t n_walls = wall_surface.size();
  // Per wall: velocity (Dim), then shift (Dim), then the time it lay where given, then its mass.
  const std::vector<double>& motion = s.real("contact/wall_motion", (2 * Dim + 2) * n_walls);
  const auto motion_of = [&](std::size_t k) { return motion.data() + k; };  // read only while walls remain
  for (std::size_t w = 0; w < n_walls; ++w) {
    const double given = motion[2 * Dim * n_walls + w], mass = motion[(2 * Dim + 1) * n_walls + w];
    sim->time_ = given;  // each wall where it was given, at that time (load_state sets the run's)
    if (wall_surface[w] < 0) {
      sim->add_rigid_plane(&planes[w * Dim], &planes[(n_walls + w) * Dim], motion_of(w * Dim), mass);
      continue;
    }
    const std::string key = "contact/surface/" + std::to_string(wall_surface[w]);
    sim->initialised_ = false;
    sim->contact_.move_walls_to(sim->time_);  // a 2D polyline is held as a surface too
    sim->contact_.add_wall_surface(sim->c_, s.real(key + "/vertices"), s.integer(key + "/faces"), motion_of(w * Dim),
                                   mass);
  }
  sim->contact_.restore_wall_motion(std::vector<double>(motion.begin(), motion.begin() + Dim * n_walls),
                                    std::vector<double>(motion.begin() + Dim * n_walls, motion.begin() + 2 * Dim * n_walls));
  sim->load_state(s);
  sim->contact_.move_walls_to(sim->time_);  // the free walls' next step starts from the run's time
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
  const SolverOptions saved = get_options(s);
  if (saved.formulation != c_.opt.formulation || saved.spacing != c_.opt.spacing || saved.h_factor != c_.opt.h_factor ||
      saved.kernel != c_.opt.kernel)
    throw std::invalid_argument("checkpoint: written with other solver options (formulation, spacing, h_factor or kernel)");
  if (c_.p.pins > 0) throw std::runtime_error("cannot load a checkpoint while views of the particle arrays are alive");

  load_particles(c_.p, s);
  c_.refresh_spacing();  // the saved order's per-particle h, before the set-up below reads it
  factors_ = PairFactors{};
  const std::vector<std::int64_t>& fa = s.integer("factors/id_a");
  const std::vector<std::int64_t>& fb = s.integer("factors/id_b", fa.size());
  const std::vector<double>& ff = s.real("factors/f", fa.size());
  for (std::size_t k = 0; k < fa.size(); ++k) factors_.set(fa[k], fb[k], ff[k]);
  // The scheme's own state (total-Lagrangian: the pair family from the reference positions in the
  // saved order, as the original set-up did, then its saved records and state); its writes to the
  // particles (B0, damage outputs) are replaced by the saved ones below.
  with_scheme([&](auto& sc) { sc.load_state(c_, s, factors_); });
  // On ranks the state above is the whole run's (a checkpoint holds nothing of a rank): the
  // partition is made again for this run's rank count, from the family just derived, as the
  // set-up of an uninterrupted run on these ranks makes it.
  if (domain_) {
    c_.domain = nullptr;
    with_scheme([&](auto& sc) {
      if constexpr (std::is_same_v<std::decay_t<decltype(sc)>, TotalLagrangian<Dim>>)
        if (sc.ready()) partition_ranks(sc.pairs().list());
    });
  }
  x_at_build_ = s.real("run/x_at_build");
  list_valid_ = s.count("run/list_valid") != 0;
  if (list_valid_) {
    // The lists as they were built: at the positions of the last build, in this storage order.
    const std::vector<double> now = c_.p.position;
    if (!x_at_build_.empty()) detail::restore(c_.p.position, x_at_build_);
    const double radius = c_.support_radius();
    with_scheme([&](auto& sc) {
      sc.rebuild_saved_lists(c_, factors_, radius * (1.0 + c_.opt.skin_factor));
      // Updated-Lagrangian: cut on this list, as the run cut its ranges at that build.
      if constexpr (std::decay_t<decltype(sc)>::kReordersAtRebuild)
        if (domain_) partition_ranks(*sc.current_list());
    });
    build_contact(c_.opt.skin_factor * radius);  // on ranks: each its own rows, among its halo
    detail::restore(c_.p.position, now);
  }
  // The set-up and the list's expansion above write derived outputs (B0, per-particle damage, the
  // broken count): the saved values go over them, so nothing depends on those being reproduced.
  load_particles(c_.p, s);
  with_scheme([&](auto& sc) { sc.restore_after_lists(c_, s); });
  detail::restore(c_.tau_B, s.real("context/tau_B", c_.tau_B.size()));
  detail::restore(c_.art_stress, s.real("context/artificial_stress", c_.art_stress.size()));
  detail::restore(c_.visc_factor, s.real("context/viscosity_factor", c_.visc_factor.size()));
  detail::restore(prescribed_power_, s.real("run/prescribed_power", prescribed_power_.size()));
  time_ = s.scalar("run/time");
  last_dt_ = s.scalar("run/last_dt");
  first_dt_ = s.scalar("run/first_dt");
  external_work_ = s.scalar("run/external_work");
  gravity_work_ = s.scalar("run/gravity_work");
  contact_.restore_friction(s.real("contact/friction_force"), s.scalar("contact/friction_work"),
                            s.real("contact/wall_drag"), s.scalar("contact/wall_work"));
  const std::size_t planes = contact_.walls().size();
  if (s.real("contact/planes").size() != 2 * Dim * planes)
    throw std::invalid_argument("checkpoint: " + std::to_string(s.real("contact/planes").size() / (2 * Dim)) +
                                " rigid walls, this simulation has " + std::to_string(planes));
  contact_.restore_walls(s.real("contact/wall_reaction", Dim * planes), s.real("contact/wall_impulse", Dim * planes));
  n_steps_ = static_cast<std::size_t>(s.count("run/steps"));
  n_rebuilds_ = static_cast<std::size_t>(s.count("run/rebuilds"));
  n_reorders_ = static_cast<std::size_t>(s.count("run/reorders"));
  initialised_ = s.count("run/initialised") != 0;
  motion_valid_ = false;  // measured afresh: a maximum, the same whichever loop takes it
}

#define SPHIMPACT_CHECKPOINT(D)                                                         \
  template SolverState Simulation<D>::save_state() const;                              \
  template void Simulation<D>::check_layout(const SolverState&);                       \
  template std::unique_ptr<Simulation<D>> Simulation<D>::from_state(const SolverState&);                \
  template void Simulation<D>::load_state(const SolverState&);
SPHIMPACT_CHECKPOINT(2)
SPHIMPACT_CHECKPOINT(3)
#undef SPHIMPACT_CHECKPOINT

}  // namespace sphimpact
