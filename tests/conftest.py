import math

import pytest

from gearpipe.eom import GearPairParameters
from gearpipe.mesh import HarmonicMeshModel

#: Baseline of the harmonic studies, MODEL.md §3.
BASELINE = dict(
    Tp=2.0, xi=0.03, eta=0.75, ea_1=0.5, ka_1=0.05, lpa_1=0.01, lga_1=0.01,
    phip_1=0.0, phig_1=0.0, phik_1=-4 * math.pi / 5, phie_1=math.pi / 2,
)


def case(**changes):
    """Mesh model and gear-pair groups of the baseline with ``changes``."""
    params = {**BASELINE, **changes}
    return HarmonicMeshModel.from_parameters(params), GearPairParameters(params["Tp"], params["xi"], params["eta"])


@pytest.fixture
def baseline():
    return case()
