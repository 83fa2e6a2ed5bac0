"""gearpipe: nonlinear frequency-response maps of gear pairs with backlash.

Implements the nonlinear time-varying (NLTV) torsional model of Wang, Lim & Li,
J. Sound Vib. 308 (2007) 302-329. The equations as implemented are in docs/model.md.
"""

__version__ = "0.1.0"
