// The exchange and reductions of a run spread over MPI ranks (Domain.h): each route's neighbourhood
// of ranks is a distributed-graph communicator (the family's and the pairs' made once, at the
// partition; the contact candidates' and the contact halo's at each list build); each exchange packs
// the fields of the particles a neighbour needs into a buffer kept per call site, and one
// MPI_Neighbor_alltoallv moves them (or its non-blocking form, MPI_Ineighbor_alltoallv, for an
// exchange begun and ended apart). A plan known on its sending side only is completed by the same
// collective over the item lists; any other plan whose two sides disagree is refused when it is set.
// Reductions are MAX/MIN (exact) or the merge of the ranks' partial trees (BlockSums.h), which adds
// in the tree's fixed order: no MPI sum of doubles.
#include "sphimpact/distributed/MpiDomain.h"

#include <mpi.h>

#include <array>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sphimpact/distributed/BlockSums.h"
#include "sphimpact/distributed/Partition.h"

namespace sphimpact {
namespace {

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI call failed: ") + what);
}

// The MPI operation of combine_partial_trees: each of the `count` elements a whole tree buffer.
void merge_trees(void* in, void* inout, int* count, MPI_Datatype* type) {
  int bytes = 0;
  MPI_Type_size(*type, &bytes);
  const std::size_t doubles = static_cast<std::size_t>(bytes) / sizeof(double);
  for (int e = 0; e < *count; ++e)
    distributed::PartialTree::merge(static_cast<const double*>(in) + e * doubles, static_cast<double*>(inout) + e * doubles);
}

class MpiDomain final : public Domain {
 public:
  explicit MpiDomain(MPI_Comm comm) {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) throw std::runtime_error("MPI is not initialised: import mpi4py's MPI before distributing a run");
    int provided = MPI_THREAD_SINGLE;
    MPI_Query_thread(&provided);
    if (provided < MPI_THREAD_FUNNELED)
      throw std::runtime_error("MPI must be initialised with at least MPI_THREAD_FUNNELED (mpi4py's default is MULTIPLE)");
    check(MPI_Comm_dup(comm, &world_), "MPI_Comm_dup");
    MPI_Comm_rank(world_, &rank_);
    MPI_Comm_size(world_, &ranks_);
  }
  ~MpiDomain() override {
    int finalised = 0;
    MPI_Finalized(&finalised);
    if (finalised) return;
    for (Path& path : paths_)
      if (path.graph != MPI_COMM_NULL) MPI_Comm_free(&path.graph);
    for (auto& [length, type] : tree_types_) MPI_Type_free(&type);
    if (merge_op_ != MPI_OP_NULL) MPI_Op_free(&merge_op_);
    MPI_Comm_free(&world_);
  }
  int rank() const override { return rank_; }
  int ranks() const override { return ranks_; }
  std::size_t route_count(Route route) const override {
    std::size_t n = 0;
    for (const std::vector<std::uint32_t>& items : paths_[static_cast<std::size_t>(route)].plan.recv) n += items.size();
    return n;
  }

  void partition(const NeighbourList& family, std::size_t n, const std::int64_t* ids) override {
    std::vector<double> cost(n);
    for (std::size_t i = 0; i < n; ++i) cost[i] = 1.0 + static_cast<double>(family.offset[i + 1] - family.offset[i]);
    std::vector<std::size_t> cuts = distributed::cost_cuts(cost, ranks_);
    same_on_every_rank(cuts, family);
    cuts_ = cuts;
    set_route(Route::Family, distributed::ghost_plan(family, cuts, rank_), n);
    check_partners(ids);
  }

  void set_route(Route route, GhostPlan plan, std::size_t items) override {
    check_sides_agree(route, plan);
    install(paths_[static_cast<std::size_t>(route)], std::move(plan), items);
  }

  // The recv lists come from the neighbours' sends, so the two sides agree by construction.
  void set_route_from_sends(Route route, GhostPlan plan, std::size_t items) override {
    Path& path = paths_[static_cast<std::size_t>(route)];
    install(path, std::move(plan), items);
    path.plan.recv = exchange_lists(path.graph, path.plan.send, MPI_UINT32_T);
  }

  const GhostPlan& plan(Route route) const override { return paths_[static_cast<std::size_t>(route)].plan; }

  void exchange(int channel, const FieldRef* fields, int count) override {
    exchange_route(Route::Family, channel, fields, count);
  }

  void exchange_route(Route route, int channel, const FieldRef* fields, int count) override {
    Path& path = paths_[static_cast<std::size_t>(route)];
    Channel& ch = pack(path, channel, fields, count);
    check(MPI_Neighbor_alltoallv(ch.send.data(), ch.send_count.data(), ch.send_displ.data(), MPI_DOUBLE, ch.recv.data(),
                                 ch.recv_count.data(), ch.recv_displ.data(), MPI_DOUBLE, path.graph),
          "MPI_Neighbor_alltoallv");
    unpack(path, ch);
  }

  void begin_exchange(int channel, const FieldRef* fields, int count) override {
    Path& path = paths_[static_cast<std::size_t>(Route::Family)];
    Channel& ch = pack(path, channel, fields, count);
    check(MPI_Ineighbor_alltoallv(ch.send.data(), ch.send_count.data(), ch.send_displ.data(), MPI_DOUBLE,
                                  ch.recv.data(), ch.recv_count.data(), ch.recv_displ.data(), MPI_DOUBLE, path.graph,
                                  &ch.request),
          "MPI_Ineighbor_alltoallv");
  }

  bool progress_exchange(int channel) override {
    std::vector<Channel>& channels = paths_[static_cast<std::size_t>(Route::Family)].channels;
    if (static_cast<std::size_t>(channel) >= channels.size()) return true;  // none begun there
    Channel& ch = channels[static_cast<std::size_t>(channel)];
    if (ch.request == MPI_REQUEST_NULL) return true;
    int done = 0;
    check(MPI_Test(&ch.request, &done, MPI_STATUS_IGNORE), "MPI_Test");
    ch.arrived = ch.arrived || done != 0;
    return done != 0;
  }

  void end_exchange(int channel) override {
    Path& path = paths_[static_cast<std::size_t>(Route::Family)];
    if (static_cast<std::size_t>(channel) >= path.channels.size() ||
        (path.channels[static_cast<std::size_t>(channel)].request == MPI_REQUEST_NULL &&
         !path.channels[static_cast<std::size_t>(channel)].arrived))
      throw std::logic_error("end_exchange: no exchange pending on channel " + std::to_string(channel));
    Channel& ch = path.channels[static_cast<std::size_t>(channel)];
    check(MPI_Wait(&ch.request, MPI_STATUS_IGNORE), "MPI_Wait");
    ch.arrived = false;
    unpack(path, ch);
  }

  void max(double* values, int count) override {
    check(MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_DOUBLE, MPI_MAX, world_), "MPI_Allreduce(MAX)");
  }
  void min(double* values, int count) override {
    check(MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_DOUBLE, MPI_MIN, world_), "MPI_Allreduce(MIN)");
  }

  void combine_partial_trees(double* tree, std::size_t doubles) override {
    // One element of a contiguous type of the whole buffer, so that the library never applies the
    // merge to a piece of it; the operation is declared non-commutative, so the ranks' trees are
    // merged in rank order (adjacent ranges only), in whatever grouping.
    if (merge_op_ == MPI_OP_NULL) check(MPI_Op_create(&merge_trees, 0, &merge_op_), "MPI_Op_create");
    MPI_Datatype* type = nullptr;
    for (auto& [length, t] : tree_types_)
      if (length == doubles) type = &t;
    if (!type) {
      tree_types_.emplace_back(doubles, MPI_DATATYPE_NULL);
      type = &tree_types_.back().second;
      check(MPI_Type_contiguous(static_cast<int>(doubles), MPI_DOUBLE, type), "MPI_Type_contiguous");
      check(MPI_Type_commit(type), "MPI_Type_commit");
    }
    check(MPI_Allreduce(MPI_IN_PLACE, tree, 1, *type, merge_op_, world_), "MPI_Allreduce(partial trees)");
  }

  void gather(double* data, std::size_t width, const std::vector<std::size_t>& starts, bool everyone) override {
    std::vector<int> counts(static_cast<std::size_t>(ranks_)), displs(static_cast<std::size_t>(ranks_));
    for (std::size_t r = 0; r < counts.size(); ++r) {
      counts[r] = static_cast<int>((starts[r + 1] - starts[r]) * width);
      displs[r] = static_cast<int>(starts[r] * width);
    }
    const std::size_t me = static_cast<std::size_t>(rank_);
    if (everyone)
      check(MPI_Allgatherv(MPI_IN_PLACE, counts[me], MPI_DOUBLE, data, counts.data(), displs.data(), MPI_DOUBLE, world_),
            "MPI_Allgatherv");
    else if (rank_ == 0)
      check(MPI_Gatherv(MPI_IN_PLACE, counts[0], MPI_DOUBLE, data, counts.data(), displs.data(), MPI_DOUBLE, 0, world_),
            "MPI_Gatherv");
    else
      check(MPI_Gatherv(data + starts[me] * width, counts[me], MPI_DOUBLE, nullptr, nullptr, nullptr, MPI_DOUBLE, 0, world_),
            "MPI_Gatherv");
  }

 private:
  struct Channel {
    int width = -1;
    std::vector<double> send, recv;
    std::vector<int> send_count, send_displ, recv_count, recv_displ;
    std::vector<FieldRef> fields;              // where the received values go
    MPI_Request request = MPI_REQUEST_NULL;    // a begun exchange's
    bool arrived = false;                      // progress saw it complete (the request is then null)
  };
  // One route: its plan, the items its fields run over, its neighbourhood communicator, and the
  // buffers of each call site.
  struct Path {
    GhostPlan plan;
    std::size_t items = 0;
    MPI_Comm graph = MPI_COMM_NULL;
    std::vector<Channel> channels;
  };

  // The channel's send buffer filled with the fields' values of the particles each neighbour needs
  // (laid out first when the width changed); the fields kept for the unpack.
  Channel& pack(Path& path, int channel, const FieldRef* fields, int count) {
    if (static_cast<std::size_t>(channel) >= path.channels.size()) path.channels.resize(static_cast<std::size_t>(channel) + 1);
    Channel& ch = path.channels[static_cast<std::size_t>(channel)];
    if (ch.request != MPI_REQUEST_NULL || ch.arrived)
      throw std::logic_error("exchange channel " + std::to_string(channel) + " already has an exchange pending");
    int width = 0;
    for (int f = 0; f < count; ++f) width += fields[f].components;
    if (width != ch.width) layout(path, ch, width);
    ch.fields.assign(fields, fields + count);
    std::size_t at = 0;
    for (const std::vector<std::uint32_t>& items : path.plan.send)
      for (const std::uint32_t i : items)
        for (const FieldRef& f : ch.fields)
          for (int a = 0; a < f.components; ++a) ch.send[at++] = f.data[index(path, f, i, a)];
    return ch;
  }

  void unpack(const Path& path, Channel& ch) {
    received_doubles_ += ch.recv.size();
    std::size_t at = 0;
    for (const std::vector<std::uint32_t>& items : path.plan.recv)
      for (const std::uint32_t j : items)
        for (const FieldRef& f : ch.fields)
          for (int a = 0; a < f.components; ++a) f.data[index(path, f, j, a)] = ch.recv[at++];
  }

  // Where component a of item i lies in a field: component-major over the route's items, or item-major.
  static std::size_t index(const Path& path, const FieldRef& f, std::size_t i, int a) {
    return f.stride ? i * f.stride + static_cast<std::size_t>(a) : static_cast<std::size_t>(a) * path.items + i;
  }

  void layout(const Path& path, Channel& ch, int width) {
    const GhostPlan& gp = path.plan;
    ch.width = width;
    const std::size_t k = gp.neighbours.size();
    ch.send_count.assign(k, 0); ch.send_displ.assign(k, 0); ch.recv_count.assign(k, 0); ch.recv_displ.assign(k, 0);
    int s = 0, r = 0;
    for (std::size_t m = 0; m < k; ++m) {
      ch.send_displ[m] = s;
      ch.send_count[m] = width * static_cast<int>(gp.send[m].size());
      s += ch.send_count[m];
      ch.recv_displ[m] = r;
      ch.recv_count[m] = width * static_cast<int>(gp.recv[m].size());
      r += ch.recv_count[m];
    }
    ch.send.assign(static_cast<std::size_t>(s), 0.0);
    ch.recv.assign(static_cast<std::size_t>(r), 0.0);
  }

  // Every rank must hold the same run (the same bodies added in the same order): the cuts and
  // the family's size are compared with rank 0's.
  void same_on_every_rank(const std::vector<std::size_t>& cuts, const NeighbourList& family) {
    std::vector<unsigned long long> mine(cuts.begin(), cuts.end());
    mine.push_back(family.size());
    std::vector<unsigned long long> root = mine;
    check(MPI_Bcast(root.data(), static_cast<int>(root.size()), MPI_UNSIGNED_LONG_LONG, 0, world_), "MPI_Bcast");
    int differs = root != mine ? 1 : 0;
    check(MPI_Allreduce(MPI_IN_PLACE, &differs, 1, MPI_INT, MPI_MAX, world_), "MPI_Allreduce");
    if (differs)
      throw std::runtime_error("rank " + std::to_string(rank_) +
                               ": the ranks hold different runs (particles or bonds differ from rank 0's); every rank "
                               "must set up the same bodies");
  }

  // A route's plan and its neighbourhood communicator; its buffers are laid out at their next use.
  void install(Path& path, GhostPlan plan, std::size_t items) {
    path.plan = std::move(plan);
    path.items = items;
    const int k = static_cast<int>(path.plan.neighbours.size());
    if (path.graph != MPI_COMM_NULL) MPI_Comm_free(&path.graph);
    check(MPI_Dist_graph_create_adjacent(world_, k, path.plan.neighbours.data(), MPI_UNWEIGHTED, k,
                                         path.plan.neighbours.data(), MPI_UNWEIGHTED, MPI_INFO_NULL, 0, &path.graph),
          "MPI_Dist_graph_create_adjacent");
    for (Channel& ch : path.channels) ch.width = -1;  // (capacity kept)
  }

  // Each neighbour of `graph` gets lists[m] (in the graph's neighbour order) and sends its own
  // list for this rank: the counts first, then the items, in two neighbourhood collectives.
  template <typename T>
  static std::vector<std::vector<T>> exchange_lists(MPI_Comm graph, const std::vector<std::vector<T>>& lists,
                                                    MPI_Datatype type) {
    const std::size_t k = lists.size();
    std::vector<int> sc(k), sd(k), rc(k), rd(k);
    std::vector<T> send;
    for (std::size_t m = 0; m < k; ++m) {
      sd[m] = static_cast<int>(send.size());
      sc[m] = static_cast<int>(lists[m].size());
      send.insert(send.end(), lists[m].begin(), lists[m].end());
    }
    check(MPI_Neighbor_alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, graph), "MPI_Neighbor_alltoall");
    int total = 0;
    for (std::size_t m = 0; m < k; ++m) {
      rd[m] = total;
      total += rc[m];
    }
    std::vector<T> recv(static_cast<std::size_t>(total));
    check(MPI_Neighbor_alltoallv(send.data(), sc.data(), sd.data(), type, recv.data(), rc.data(), rd.data(), type,
                                 graph),
          "MPI_Neighbor_alltoallv");
    std::vector<std::vector<T>> received(k);
    for (std::size_t m = 0; m < k; ++m) received[m].assign(recv.begin() + rd[m], recv.begin() + rd[m] + rc[m]);
    return received;
  }

  // Both sides of each exchange of a route must agree (each names the other, one sends what the
  // other expects), or its neighbourhood collectives would hang or truncate: one all-to-all of
  // counts over every rank makes a disagreement an error naming the ranks, on every rank.
  void check_sides_agree(Route route, const GhostPlan& plan) {
    static const char* const names[] = {"family", "pairs", "contact", "contact halo"};
    const std::size_t R = static_cast<std::size_t>(ranks_);
    std::vector<long long> sends(R, -1), arriving(R, -1), expected(R, -1);  // -1: not a neighbour
    for (std::size_t m = 0; m < plan.neighbours.size(); ++m) {
      const std::size_t r = static_cast<std::size_t>(plan.neighbours[m]);
      sends[r] = static_cast<long long>(plan.send[m].size());
      expected[r] = static_cast<long long>(plan.recv[m].size());
    }
    check(MPI_Alltoall(sends.data(), 1, MPI_LONG_LONG, arriving.data(), 1, MPI_LONG_LONG, world_), "MPI_Alltoall");
    std::string problem;
    auto count = [](long long c) { return c < 0 ? std::string("nothing (not a neighbour)") : std::to_string(c) + " items"; };
    for (std::size_t r = 0; r < R && problem.empty(); ++r)
      if (arriving[r] != expected[r])
        problem = "rank " + std::to_string(r) + " sends " + count(arriving[r]) + ", this rank expects " + count(expected[r]);
    int bad = problem.empty() ? 0 : 1;
    check(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, world_), "MPI_Allreduce");
    const std::string where = "rank " + std::to_string(rank_) + ": the " + names[static_cast<int>(route)] + " route's plans disagree: ";
    if (!problem.empty()) throw std::runtime_error(where + problem);
    if (bad) throw std::runtime_error(where + "another rank's do not match what it receives");
  }

  // Every ghost must come from the rank that owns it: each rank sends the ids of what it will
  // send, and what arrives must be the ids of the bond partners this rank expects, in order.
  void check_partners(const std::int64_t* ids) {
    const GhostPlan& gp = paths_[0].plan;
    const std::size_t k = gp.neighbours.size();
    std::vector<std::vector<long long>> sent(k);
    for (std::size_t m = 0; m < k; ++m)
      for (const std::uint32_t i : gp.send[m]) sent[m].push_back(ids[i]);
    const std::vector<std::vector<long long>> arrived = exchange_lists(paths_[0].graph, sent, MPI_LONG_LONG);
    std::string missing;
    for (std::size_t m = 0; m < k && missing.empty(); ++m) {
      const std::size_t got = arrived[m].size();
      for (std::size_t t = 0; t < gp.recv[m].size(); ++t) {
        const std::int64_t want = ids[gp.recv[m][t]];
        if (t >= got || arrived[m][t] != want) {
          missing = "the bond partner id " + std::to_string(want) + " did not arrive from its owner, rank " +
                    std::to_string(gp.neighbours[m]);
          break;
        }
      }
      if (missing.empty() && got != gp.recv[m].size())
        missing = "rank " + std::to_string(gp.neighbours[m]) + " sends " + std::to_string(got) + " ghosts, " +
                  std::to_string(gp.recv[m].size()) + " expected";
    }
    int bad = missing.empty() ? 0 : 1;
    check(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, world_), "MPI_Allreduce");
    if (!missing.empty()) throw std::runtime_error("rank " + std::to_string(rank_) + ": " + missing);
    if (bad) throw std::runtime_error("rank " + std::to_string(rank_) + ": another rank's bond partners were not found");
  }

  MPI_Comm world_ = MPI_COMM_NULL;
  int rank_ = 0, ranks_ = 1;
  std::array<Path, static_cast<std::size_t>(Route::Count)> paths_;
  // combine_partial_trees: the merge operation and a buffer type per buffer length.
  MPI_Op merge_op_ = MPI_OP_NULL;
  std::vector<std::pair<std::size_t, MPI_Datatype>> tree_types_;
};

}  // namespace

std::shared_ptr<Domain> mpi_domain(std::int64_t fortran_handle) {
  return std::make_shared<MpiDomain>(MPI_Comm_f2c(static_cast<MPI_Fint>(fortran_handle)));
}

}  // namespace sphimpact
