"""A plant that refuses fmi2Reset, as some tools' exports do (AMESim: "fmi2Reset called. This
is not allowed"): a one-mass heave model (pythonfmu, FMI 2.0 Co-Simulation) for the interop
checks. pythonfmu's fmi2Reset builds the Python object again, so the constructor refuses every
second construction of an instance name: the first instantiation works, its Reset fails, a
fresh instantiation (the third construction) works, and so on.

    z'' = -w^2 z - 2 zeta w z' + g (u_fr + u_fl + u_rr + u_rl)     (z [mm])

Build:  pythonfmu build -f python/reset_refusing_plant.py
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Real

INPUTS = ["u_fr", "u_fl", "u_rr", "u_rl"]
OUTPUTS = ["z", "zdot", "zddot", "theta"]
# constructions per instance name in this process (Reset constructs again)
BUILT = {}


class ResetRefusingPlant(Fmi2Slave):
    author = "suspension-codesign"
    description = "One-mass heave plant whose fmi2Reset always fails (interop tests)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        name = kwargs.get("instance_name", "")
        BUILT[name] = BUILT.get(name, 0) + 1
        if BUILT[name] % 2 == 0:
            raise RuntimeError("fmi2Reset called. This is not allowed")
        self.w, self.zeta, self.g = 2 * 3.14159 * 1.5, 0.3, 20.0
        self.x, self.v = 0.0, 0.0
        for name in INPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input, description="actuator command [Nm]"))
        for name in OUTPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        u = self.u_fr + self.u_fl + self.u_rr + self.u_rl
        a = -self.w * self.w * self.x - 2 * self.zeta * self.w * self.v + self.g * u
        self.v += a * step_size
        self.x += self.v * step_size
        self.z, self.zdot, self.zddot, self.theta = self.x, self.v, a, 0.0
        return True
