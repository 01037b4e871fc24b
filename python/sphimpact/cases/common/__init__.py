"""What the case modules share (no case is defined here; each case is one module of ``sphimpact.cases``):

- ``base``: the parameter table (``Parameter``), the five-stage ``Case``, ``Setup``, ``Output``, summary.json;
- ``runner``: the SPH scheme stage (``sph_scheme``), ``run_case``, the units of results.h5, ``energy_error``;
  ``run_loop``: the run loop behind ``run_case`` (recorder, checkpointer, stop rule);
- material tables: ``johnson_cook`` (the Johnson-Cook metal, Weldox 460 E);
- geometry: ``axisymmetric`` (the scheme check and meridian lattices of bodies of revolution);
- the struck cantilever: ``cantilever`` (SPH set-up in 2D or 3D and probes), ``cantilever_model`` (its
  parameters, section formulas, theory and analysis), ``hinge_record``, ``fibre_beam`` (the fibre beam
  model's set-up and run), figures in ``cantilever_plots`` and ``beam_plots``;
- fracture: ``perforation`` (a projectile through a clamped plate: probes, end-of-run rule, final state),
  ``fracture_plots`` (damage maps, crack paths, final states);
- signals: ``periods`` (a period from zero crossings).
"""
