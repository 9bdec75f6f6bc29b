"""A hostile plant for the isolation tests: a one-mass heave model (pythonfmu, FMI 2.0
Co-Simulation) that crashes the process hosting it as soon as any actuator command exceeds
`threshold` [Nm]. The default road alone drives the commands to 14 Nm, so the passive rig
never crashes it and designs whose control adds more than about 1 Nm do.

    z'' = -w^2 z - 2 zeta w z' + g (u_fr + u_fl + u_rr + u_rl)     (z [mm])

mode: 0 never crash, 1 segfault (SIGSEGV), 2 abort (SIGABRT), 3 hang (never return), 4 NaN
outputs from then on (a plant that diverges without saying so), 5 the C library's exit(0).
With CRASH_PLANT_EXIT=instantiate in the environment, every instance calls exit(0) while it
is being instantiated (as a tool's FMU that dislikes its host might).

Build:  pythonfmu build -f python/crash_plant.py
"""

import ctypes
import os
import time

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

INPUTS = ["u_fr", "u_fl", "u_rr", "u_rl"]
OUTPUTS = ["z", "zdot", "zddot", "theta"]


class CrashPlant(Fmi2Slave):
    author = "suspension-codesign"
    description = "One-mass heave plant that crashes its host beyond a command threshold (tests)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if os.environ.get("CRASH_PLANT_EXIT") == "instantiate":
            ctypes.CDLL(None).exit(0)
        self.w, self.zeta, self.g = 2 * 3.14159 * 1.5, 0.3, 20.0
        self.mode, self.threshold = 1, 15.0
        self.x, self.v = 0.0, 0.0
        for name in INPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input, description="actuator command [Nm]"))
        for name in OUTPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output))
        self.register_variable(Integer("mode", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("threshold", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))

    def crash(self):
        if self.mode == 1:
            ctypes.string_at(0)
        elif self.mode == 2:
            os.abort()
        elif self.mode == 3:
            while True:
                time.sleep(60)
        elif self.mode == 4:
            self.x = self.v = float("nan")
        elif self.mode == 5:
            ctypes.CDLL(None).exit(0)

    def do_step(self, current_time, step_size):
        u = [getattr(self, name) for name in INPUTS]
        if max(abs(x) for x in u) > self.threshold or self.x != self.x:
            self.crash()
        a = -self.w * self.w * self.x - 2 * self.zeta * self.w * self.v + self.g * sum(u)
        self.v += step_size * a
        self.x += step_size * self.v
        self.z, self.zdot, self.zddot, self.theta = self.x, self.v, a, 0.0
        return True
