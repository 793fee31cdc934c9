"""jamshear: frictional jammed disks under oscillatory shear (Otsuki & Hayakawa, PRE 95, 062902).

The package is laid out along the data flow::

    params      contact-law and run parameters (paper defaults)
    contact     the Cundall-Strack contact law (one small numba function)
    neighbours  cell list + Verlet list for a Lees-Edwards box, history carry-over
    integrator  SLLOD leapfrog kernel, stress and observables
    state       the State container (structure of arrays)
    protocols   prepare -> compress -> shear / run
    io          HDF5 state and run files (schema, atomic writes, provenance)
    moduli      G (storage) and G'' (loss) per period, noise estimate
    dataset     aggregation of many runs into an xarray Dataset
    analysis    phi_c(mu), scaling fits, Q, exponents
    figures     Figs. 1-17 of the paper, 18 beyond it; report: the reproduction report
    cli         the ``jamshear`` command
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
