"""A plant exported by another tool: the surrogate suspension with a hardening heave
spring, written in Python and built with pythonfmu (FMI 2.0 Co-Simulation).

    dx/dt = A x + B u - e_zdot * k3 * z^3      (z in m; k3 in 1/(m^2 s^2))
    y     = C x                                 (z [mm], zdot [mm/s], zddot [mm/s^2], theta [mrad])

With k3 = 0 this is the linear surrogate; the master must then reproduce its FV
(85,526 um/s^2 on the default road) up to the RK4 integration error (one RK4 step per 1 ms
communication step: below 1e-3 um/s^2 here, and 3 s per evaluation instead of 8 s with 4).

Build:  pythonfmu build -f python/nonlinear_plant.py models/data/surrogate_plant.json
"""

import json
import os

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

INPUTS = ["u_fr", "u_fl", "u_rr", "u_rl"]
OUTPUTS = ["z", "zdot", "zddot", "theta"]
SUBSTEPS = 1


class NonlinearPlant(Fmi2Slave):
    author = "suspension-codesign"
    description = "Surrogate suspension plant with a hardening heave spring (pythonfmu)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with open(os.path.join(self.resources, "surrogate_plant.json")) as f:
            p = json.load(f)["plant"]
        self.A, self.B, self.C = p["A"], p["B"], p["C"]
        self.n = len(self.A)
        self.x = [0.0] * self.n
        self.k3 = 0.0
        for name in INPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input, description="actuator command [Nm]"))
        for name in OUTPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output))
        self.register_variable(Real("k3", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                    description="cubic heave stiffness per unit mass [1/(m^2 s^2)]"))
        self._outputs()

    def _f(self, x, u):
        dx = [sum(a * xi for a, xi in zip(row, x)) + sum(b * ui for b, ui in zip(brow, u)) for row, brow in zip(self.A, self.B)]
        dx[1] -= self.k3 * x[0] ** 3
        return dx

    def _outputs(self):
        y = [sum(c * xi for c, xi in zip(row, self.x)) for row in self.C]
        # the zddot row of C is the linear part; add the spring term (in mm/s^2)
        y[2] -= 1000.0 * self.k3 * self.x[0] ** 3
        for name, v in zip(OUTPUTS, y):
            setattr(self, name, v)

    def do_step(self, current_time, step_size):
        u = [getattr(self, name) for name in INPUTS]
        h = step_size / SUBSTEPS
        for _ in range(SUBSTEPS):
            self.x = rk4(self._f, self.x, u, h)
        self._outputs()
        return True


def rk4(f, x, u, h):
    """One classical Runge-Kutta step of dx/dt = f(x, u) with u held."""
    k1 = f(x, u)
    k2 = f([a + 0.5 * h * b for a, b in zip(x, k1)], u)
    k3 = f([a + 0.5 * h * b for a, b in zip(x, k2)], u)
    k4 = f([a + h * b for a, b in zip(x, k3)], u)
    return [a + h / 6.0 * (b + 2.0 * c + 2.0 * d + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4)]
