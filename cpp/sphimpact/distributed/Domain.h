#pragma once
// What the driver asks of a run spread over several processes (internal to the solver): each rank
// owns a contiguous range [begin, end) of the global storage order, cut on block boundaries
// (BlockSums.h); every rank holds the arrays of the whole run in that order, computes only its
// own particles and receives the ghosts' fields (the bond partners owned by other ranks) from
// their owners. This interface has no MPI in it: a build without MPI compiles the solver against
// it and never makes one; MpiDomain.cpp is the implementation (SPHIMPACT_MPI builds only).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sphimpact/neighbours/CellList.h"

namespace sphimpact {

/// One field in an exchange: component-major over the route's n items (data[c * n + i]), or, with
/// a stride, item-major (data[i * stride + c]: a pair record's slot, a per-particle 3x3 tensor).
struct FieldRef {
  double* data;
  int components;
  std::size_t stride = 0;
};

/// What one rank sends each of its neighbours and receives from each (items: particle or pair
/// indices, ascending), for one route of the exchange.
struct GhostPlan {
  std::vector<int> neighbours;
  std::vector<std::vector<std::uint32_t>> send, recv;
};

/// The routes an exchange takes: the bond partners (set by partition), the pairs across a cut
/// (from their owning rank to the other end's), the contact candidates (set at each list build),
/// the contact halo (the particles near a rank's box, whose positions its list build searches).
enum class Route : int { Family = 0, Pairs = 1, Contact = 2, Halo = 3, Count };

class Domain {
 public:
  virtual ~Domain() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  /// Cut n particles into the ranks' ranges by cost (the particle's family size) on block
  /// boundaries, find the ghosts from the fixed reference family (CSR over the n particles, both
  /// directions of each pair) and set up the neighbourhood of ranks that share pairs; every bond
  /// partner is checked to arrive from its owner (an error otherwise). Collective.
  virtual void partition(const NeighbourList& family, std::size_t n, const std::int64_t* ids) = 0;
  bool partitioned() const { return !cuts_.empty(); }
  /// This rank's particles; cuts(): every rank's range starts, ranks() + 1 values, the last n.
  std::size_t begin() const { return cuts_[static_cast<std::size_t>(rank())]; }
  std::size_t end() const { return cuts_[static_cast<std::size_t>(rank()) + 1]; }
  const std::vector<std::size_t>& cuts() const { return cuts_; }
  /// The ghosts' values of these fields from their owners, into this rank's arrays. channel: a
  /// small number naming the call site, whose buffers are kept from one step to the next.
  /// Collective over the neighbourhood.
  virtual void exchange(int channel, const FieldRef* fields, int count) = 0;
  /// Another route's plan over `items` items (the pairs, or the particles again). Collective:
  /// every rank sets the same route at the same point of the run; its buffers are laid out again.
  virtual void set_route(Route route, GhostPlan plan, std::size_t items) = 0;
  /// set_route for a plan whose sends each rank knows only for itself (its neighbours, which must
  /// name it too, and per neighbour the items it sends): its recv lists are filled from what they
  /// send (plan(route) then has them). Collective.
  virtual void set_route_from_sends(Route route, GhostPlan sends, std::size_t items) = 0;
  /// The exchange of a route set by set_route (channel: as exchange's, per route).
  virtual void exchange_route(Route route, int channel, const FieldRef* fields, int count) = 0;
  /// exchange() in two halves, so that work that needs no ghost runs while the data moves: begin
  /// packs the owned values (final by then) and posts the transfer; progress lets it advance and
  /// says whether it is done; end waits for it and writes the ghosts. Between begin and end the
  /// fields must stay where they are, their owned values unchanged and their ghosts unread. The
  /// rank's main thread only (MPI_THREAD_FUNNELED), one pending exchange per channel.
  virtual void begin_exchange(int channel, const FieldRef* fields, int count) = 0;
  virtual bool progress_exchange(int channel) = 0;
  virtual void end_exchange(int channel) = 0;
  /// The route's plan (Family: the bond partners' of partition).
  virtual const GhostPlan& plan(Route route) const = 0;
  /// Exact reductions over all ranks, in place (max and min never round).
  virtual void max(double* values, int count) = 0;
  virtual void min(double* values, int count) = 0;
  /// Every rank's partial tree (BlockSums.h: the nodes that tile its blocks, a buffer of `doubles`
  /// doubles, the same length on every rank) merged in rank order into the whole tree, in place on
  /// every rank. Collective.
  virtual void combine_partial_trees(double* tree, std::size_t doubles) = 0;
  /// Rank 0 (every rank with everyone) receives items [starts[r], starts[r + 1]) of data (width
  /// doubles each) from rank r, for every r, over its own copy: its array is then complete.
  /// Collective.
  virtual void gather(double* data, std::size_t width, const std::vector<std::size_t>& starts, bool everyone) = 0;
  /// The halo's size: the ghosts this rank receives at each exchange (route_count: on a route; the
  /// contact halo's, at the last list build), and the doubles it has received over all exchanges so
  /// far (for the scaling figures of benchmarks/rank_scaling.py).
  virtual std::size_t route_count(Route route) const = 0;
  std::size_t ghost_count() const { return route_count(Route::Family); }
  std::uint64_t received_doubles() const { return received_doubles_; }

 protected:
  std::vector<std::size_t> cuts_;
  std::uint64_t received_doubles_ = 0;
};

}  // namespace sphimpact
