"""The surrogate as another tool exports a plant: inputs u1..u4, outputs y1..y4 in SI units
(m, m/s, m/s2, rad, where the surrogate's are mm, mm/s, mm/s^2, mrad), built with pythonfmu
(FMI 2.0 Co-Simulation) from nonlinear_plant.py's linear model (k3 = 0) and its RK4 step.
pythonfmu writes no units, so the interop check adds the unit attributes to the model
description (and no UnitDefinitions: the master reads the names).

Build:  pythonfmu build -f python/si_plant.py python/nonlinear_plant.py models/data/surrogate_plant.json
"""

import json
import os

from pythonfmu import Fmi2Causality, Fmi2Slave, Real

import nonlinear_plant

INPUTS = ["u1", "u2", "u3", "u4"]
OUTPUTS = ["y1", "y2", "y3", "y4"]
# the surrogate's outputs are in mm, mm/s, mm/s^2 and mrad
TO_SI = 1e-3


class SiPlant(Fmi2Slave):
    author = "suspension-codesign"
    description = "Surrogate suspension plant in SI units with other names (pythonfmu)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with open(os.path.join(self.resources, "surrogate_plant.json")) as f:
            p = json.load(f)["plant"]
        self.A, self.B, self.C = p["A"], p["B"], p["C"]
        self.x, self.k3 = [0.0] * len(self.A), 0.0
        for name in INPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input, description="actuator command"))
        for name in OUTPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    # the model and its step are nonlinear_plant's, with k3 = 0
    _f = nonlinear_plant.NonlinearPlant._f

    def do_step(self, current_time, step_size):
        self.x = nonlinear_plant.rk4(self._f, self.x, [getattr(self, n) for n in INPUTS], step_size)
        for name, row in zip(OUTPUTS, self.C):
            setattr(self, name, TO_SI * sum(c * xi for c, xi in zip(row, self.x)))
        return True
