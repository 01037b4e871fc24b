#pragma once
// The distributed module's part of the Simulation classes (bindings of distributed/): handing a
// run its communicator, and rank 0's gather before output. A build without MPI keeps the names,
// and distribute() says in one line that the build has none.
#include <pybind11/pybind11.h>

#include <cstdint>
#include <stdexcept>

#include "sphimpact/solver/Simulation.h"
#ifdef SPHIMPACT_HAS_MPI
#include "sphimpact/distributed/MpiDomain.h"
#endif

template <int Dim, class Class>
void bind_distribution(Class& cls) {
  using S = sphimpact::Simulation<Dim>;
  cls.def("distribute",
          [](S& s, std::int64_t fortran_handle) {
#ifdef SPHIMPACT_HAS_MPI
            s.distribute(sphimpact::mpi_domain(fortran_handle));
#else
            (void)s; (void)fortran_handle;
            throw std::runtime_error("this build of sphimpact has no MPI: install Open MPI (libopenmpi-dev) and rebuild");
#endif
          },
          pybind11::arg("fortran_handle"),
          "Spread the run over the communicator with this Fortran handle (mpi4py: comm.py2f()); collective, "
          "before the first step, with the same bodies on every rank.")
      .def("gather", &S::gather, pybind11::arg("everyone"),
           "Make rank 0's arrays (every rank's with everyone) complete: collective; nothing in a serial run.")
      .def("gather_for_checkpoint", &S::gather_for_checkpoint,
           "gather(False) and the positions at the last contact-list build, before rank 0 saves the state: "
           "collective; nothing in a serial run.")
      .def_property_readonly("distributed", &S::distributed)
      .def_property_readonly("rank", &S::rank)
      .def_property_readonly("ranks", &S::ranks)
      // The halo, for the scaling figures: 0 in a serial run or before the partition.
      .def_property_readonly("owned_count",
                             [](const S& s) -> std::size_t {
                               const sphimpact::Domain* d = s.domain();
                               return d && d->partitioned() ? d->end() - d->begin() : s.particles().n;
                             })
      .def_property_readonly("ghost_count",
                             [](const S& s) -> std::size_t { return s.domain() && s.domain()->partitioned() ? s.domain()->ghost_count() : 0; })
      .def_property_readonly("contact_halo_count",
                             [](const S& s) -> std::size_t {
                               return s.domain() && s.domain()->partitioned() ? s.domain()->route_count(sphimpact::Route::Halo) : 0;
                             })
      .def_property_readonly("exchanged_doubles", [](const S& s) -> std::uint64_t {
        return s.domain() ? s.domain()->received_doubles() : 0;
      });
}
