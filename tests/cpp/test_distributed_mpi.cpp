// A total-Lagrangian run over the ranks of MPI_COMM_WORLD (run by ctest through mpiexec -n 2)
// against the same run stepped serially in the same process: after the gather, rank 0 holds every
// particle field and the energies of the serial run, bit for bit; and a serial checkpoint continued
// on the ranks.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphimpact/distributed/MpiDomain.h"
#include "sphimpact/solver/Simulation.h"

using namespace sphimpact;

namespace {

MaterialParameters plastic() {
  MaterialParameters m;
  m.density = 2700; m.youngs_modulus = 70e9; m.poisson_ratio = 0.33;
  m.strength.kind = StrengthKind::J2;
  m.strength.yield_stress = 35e6;
  return m;
}

// A plastic strip 120 x 12 spacings in a shaking velocity field, row-major positions.
void strip(Simulation<2>& sim) {
  const int nx = 120, ny = 12;
  const double dx = 0.0025;
  std::vector<double> x, v;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      x.push_back(i * dx); x.push_back(j * dx);
      v.push_back(0.0); v.push_back(20.0 * std::sin(i * dx * 30.0) + 4.0 * std::cos(7.0 * j + i));
    }
  sim.add_body("strip", x.size() / 2, x.data(), nullptr, v.data(), nullptr, plastic());
}

SolverOptions options() {
  SolverOptions o;
  o.spacing = 0.0025;
  o.hourglass_alpha = 0.1;
  return o;
}

}  // namespace

TEST(DistributedMpi, TwoRanksEqualTheSerialRun) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  Simulation<2> serial(options()), ranks(options());
  strip(serial);
  strip(ranks);
  ranks.distribute(mpi_domain(MPI_Comm_c2f(MPI_COMM_WORLD)));
  serial.steps(150);
  ranks.steps(150);
  const Energies es = serial.energies(), er = ranks.energies();
  ranks.gather(false);
  EXPECT_EQ(ranks.ranks(), size);
  EXPECT_EQ(es.kinetic, er.kinetic);
  EXPECT_EQ(es.internal, er.internal);
  EXPECT_EQ(es.hourglass_work, er.hourglass_work);
  EXPECT_EQ(serial.time(), ranks.time());
  if (rank != 0) return;
  ParticleStore<2>& a = serial.particles();
  ParticleStore<2>& b = ranks.particles();
  std::vector<std::vector<double>*> fa, fb;
  a.for_each_field([&](const char*, std::vector<double>& f, int) { fa.push_back(&f); });
  b.for_each_field([&](const char*, std::vector<double>& f, int) { fb.push_back(&f); });
  const std::vector<std::string> names = ParticleStore<2>::field_names();
  for (std::size_t k = 0; k < fa.size(); ++k) EXPECT_TRUE(*fa[k] == *fb[k]) << names[k];
  // Every array of the checkpoint state; the serial run takes no fused step here (plastic body).
  const SolverState sa = serial.save_state(), sb = ranks.save_state();
  for (const auto& [key, values] : sa.reals) EXPECT_TRUE(sb.reals.at(key) == values) << key;
  for (const auto& [key, values] : sa.integers) EXPECT_TRUE(sb.integers.at(key) == values) << key;
  // The springs slipped (a pair across the cut keeps its slip on both ranks, each its own copy).
  const std::vector<double>& slip = sa.reals.at("tl/pairs/state/hourglass_slip");
  std::size_t slipped = 0;
  for (double s : slip) slipped += s != 0.0;
  EXPECT_GT(slipped, 0u);
}

// A checkpoint written serially at step 60 continued on the ranks to step 150 (the partition made
// again at the load), against the serial run never stopped: every particle field and state array.
TEST(DistributedMpi, ASerialCheckpointContinuesOnTheRanks) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  Simulation<2> serial(options()), resumed(options());
  strip(serial);
  strip(resumed);
  serial.steps(60);
  const SolverState at60 = serial.save_state();
  resumed.distribute(mpi_domain(MPI_Comm_c2f(MPI_COMM_WORLD)));
  resumed.load_state(at60);
  serial.steps(90);
  resumed.steps(90);
  // Spread over the ranks (a rank computing the whole run alone would give the same bits): the
  // ghosts were exchanged, which only a partitioned run does.
  EXPECT_GT(resumed.timings().exchange, 0.0);
  const Energies es = serial.energies(), er = resumed.energies();
  EXPECT_EQ(es.kinetic, er.kinetic);
  EXPECT_EQ(es.hourglass_work, er.hourglass_work);
  resumed.gather(false);
  if (rank != 0) return;
  const SolverState sa = serial.save_state(), sb = resumed.save_state();
  EXPECT_EQ(sb.count("run/steps"), 150);
  for (const auto& [key, values] : sa.reals) EXPECT_TRUE(sb.reals.at(key) == values) << key;
  for (const auto& [key, values] : sa.integers) EXPECT_TRUE(sb.integers.at(key) == values) << key;
}

// A route whose two sides disagree is an error on every rank at set_route, not a hang in its first
// exchange: a rank expecting more than its neighbour sends, and a rank naming a neighbour that
// does not name it.
TEST(DistributedMpi, ARouteWhoseSidesDisagreeIsAnErrorOnEveryRank) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  ASSERT_EQ(size, 2);
  std::shared_ptr<Domain> domain = mpi_domain(MPI_Comm_c2f(MPI_COMM_WORLD));
  GhostPlan agreeing;
  agreeing.neighbours = {1 - rank};
  agreeing.send = {{0, 1}};
  agreeing.recv = {{2, 3}};
  EXPECT_NO_THROW(domain->set_route(Route::Contact, agreeing, 4));
  GhostPlan short_by_one = agreeing;
  short_by_one.recv = {{2, 3, 4}};
  try {
    domain->set_route(Route::Contact, short_by_one, 5);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the contact route's plans disagree: rank " + std::to_string(1 - rank) +
                                         " sends 2 items, this rank expects 3 items"),
              std::string::npos)
        << e.what();
  }
  GhostPlan one_sided;
  if (rank == 0) one_sided = agreeing;
  try {
    domain->set_route(Route::Halo, one_sided, 4);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the contact halo route's plans disagree"), std::string::npos) << e.what();
  }
}

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  ::testing::InitGoogleTest(&argc, argv);
  const int failed = RUN_ALL_TESTS();
  int any = failed;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return any;
}
