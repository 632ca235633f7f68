"""bvi_nb: random vibration of bridge-vehicle interaction (VBI) systems.

A thin, tested helper package behind the notebooks in ``notebooks/``: road roughness
sampling (:mod:`bvi_nb.roughness`), slab-girder finite-element bridges
(:mod:`bvi_nb.bridges`), vehicles and the coupled time integration
(:mod:`bvi_nb.vehicles`, :mod:`bvi_nb.simulate`), Monte Carlo statistics
(:mod:`bvi_nb.montecarlo`), DAF distribution fitting (:mod:`bvi_nb.fitting`) and the seed
paper's study (:mod:`bvi_nb.paper`). All quantities are SI: m, s, kg, N, Pa, Hz.
"""

__version__ = "0.1.0"
