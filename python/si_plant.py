"""The surrogate as another tool exports a plant: inputs u1..u4, outputs y1..y4 in SI units
(m, m/s, m/s2, rad, where the surrogate's are mm, mm/s, mm/s^2 and mrad), built with pythonfmu
(FMI 2.0 Co-Simulation only: no state derivatives, no matrices in the archive, as a tool's
co-simulation export hides them). Each step holds the inputs and advances the states exactly
(the zero-order-hold matrices of the step, by a matrix exponential written here: the FMU runs
in whatever Python embeds it, numpy or not). pythonfmu writes no units, so the interop check
adds the unit attributes to the model description (and no UnitDefinitions: the master reads
the names).

Build:  pythonfmu build -f python/si_plant.py models/data/surrogate_plant.json
"""

import json
import os

from pythonfmu import Fmi2Causality, Fmi2Slave, Real

INPUTS = ["u1", "u2", "u3", "u4"]
OUTPUTS = ["y1", "y2", "y3", "y4"]
# the surrogate's outputs are in mm, mm/s, mm/s^2 and mrad
TO_SI = 1e-3


def matmul(a, b):
    bt = list(zip(*b))
    return [[sum(x * y for x, y in zip(row, col)) for col in bt] for row in a]


def zoh(a, b, h):
    """exp([[A, B], [0, 0]] h) = [[Ad, Bd], [0, I]]: scaled until its norm is below 1/2,
    18 terms of the series, squared back."""
    n, m = len(a), len(b[0])
    size = n + m
    mat = [[(a[i][j] if j < n else b[i][j - n]) * h if i < n else 0.0 for j in range(size)] for i in range(size)]
    norm = max(sum(abs(v) for v in row) for row in mat)
    squarings = 0
    while norm > 0.5:
        norm /= 2.0
        squarings += 1
    mat = [[v / 2.0**squarings for v in row] for row in mat]
    result = [[1.0 if i == j else 0.0 for j in range(size)] for i in range(size)]
    term = [row[:] for row in result]
    for k in range(1, 19):
        term = [[v / k for v in row] for row in matmul(term, mat)]
        result = [[x + y for x, y in zip(r, t)] for r, t in zip(result, term)]
    for _ in range(squarings):
        result = matmul(result, result)
    return [row[:n] for row in result[:n]], [row[n:] for row in result[:n]]


class SiPlant(Fmi2Slave):
    author = "suspension-codesign"
    description = "Surrogate suspension plant in SI units with other names (pythonfmu)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with open(os.path.join(self.resources, "surrogate_plant.json")) as f:
            p = json.load(f)["plant"]
        self.A, self.B, self.C = p["A"], p["B"], p["C"]
        self.x = [0.0] * len(self.A)
        # the step's matrices, per step size met
        self.sampled = {}
        for name in INPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input, description="actuator command"))
        for name in OUTPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if step_size not in self.sampled:
            self.sampled[step_size] = zoh(self.A, self.B, step_size)
        ad, bd = self.sampled[step_size]
        u = [getattr(self, n) for n in INPUTS]
        x = self.x
        self.x = [sum(a * xi for a, xi in zip(ra, x)) + sum(b * ui for b, ui in zip(rb, u)) for ra, rb in zip(ad, bd)]
        for name, row in zip(OUTPUTS, self.C):
            setattr(self, name, TO_SI * sum(c * xi for c, xi in zip(row, self.x)))
        return True
