"""Core workloads shared by the A/B probes (bench_ab.py: CPU time, bench_instructions.py).

Imported by the probe processes of both trees, so it uses only the public core API that
both the tree under test and the revision it is compared with have.
"""

import numpy as np


def variants(base, count):
    """Return ``count`` copies of ``base`` with every design variable scaled in [0.75, 1.25].

    The same random draws in every call (seed 1), so that both trees run the same models.
    """
    names = base.design_variable_names()
    rng = np.random.default_rng(1)
    values = base.values(names)
    return [base.with_values(dict(zip(names, values * rng.uniform(0.75, 1.25, len(names)))))
            for _ in range(count)]


def stepper_replay(stepper, motion, samples=3001, dt_s=1e-4):
    """Return a function that resets ``stepper`` and advances it over ``motion`` at 10 kHz."""
    t = np.arange(samples) * dt_s
    s = motion.sample(t)

    def steps():
        stepper.reset(0.0, s.pos[0], s.vel[0], s.acc[0])
        for k in range(1, t.shape[0]):
            stepper.advance(t[k], s.pos[k], s.vel[k], s.acc[k])
    return steps
