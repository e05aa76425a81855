"""A/B speed of the core: this tree against a git revision, in the same run, alternating.

    PYTHONPATH=. python bench/bench_ab.py --rev caca7d1 [--rounds 3]

The revision is exported (``git archive``) into a temporary directory; each round times,
in a fresh process per tree (each with its own numba cache, warmed first), the figures of
bench/bench_core.py that a kernel change can move: a 300 ms LAB run (V1 rad, V5B rad,
V5B deg; dt 1 and 0.5 ms), a batch of V5B variants (kinematic channels and with loads, dt 2
and 1 ms) and ``Stepper.advance`` per 10 kHz sample. Rounds alternate A and B so that load
from other jobs on a shared machine hits both alike; the best of all rounds is printed with
the ratio B / A (B = this tree; > 1 is slower). All figures are CPU time of the probe
process (process_time, all threads), which other jobs on a shared machine inflate far less
than the wall clock.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

PROBE = r"""
import json, os, sys, time
sys.path.insert(0, os.environ['AB_ROOT'])
sys.path.insert(1, os.environ['AB_BENCH'])
from core_workloads import stepper_replay, variants
from enm2d_ros.core.parameters import load_model
from enm2d_ros.core.pulses import lab_standin_pulse
from enm2d_ros.core.simulate import Stepper, simulate, simulate_many
from enm2d_ros.core.t1_motion import SeatRideMotion
LAB = SeatRideMotion(lab_standin_pulse())
MODELS = os.path.join(os.environ['AB_ROOT'], 'config', 'models')
REP = int(os.environ['AB_REP'])


def best(func, repeat):
    # CPU time of this process (all its threads): on a shared machine the wall clock also
    # counts the time other jobs hold the cores
    func()
    out = float('inf')
    for _ in range(repeat):
        start = time.process_time()
        func()
        out = min(out, time.process_time() - start)
    return out


def model(name, **options):
    return load_model(os.path.join(MODELS, f'{name}.yaml'), **options)


fig = {}
for name, unit in (('v1', 'rad'), ('v5b', 'rad'), ('v5b', 'deg')):
    mdl = model(name, spring_angle_unit=unit)
    for dt in (1e-3, 0.5e-3):
        fig[f'run {name} {unit} dt {dt * 1e3:g} ms [ms]'] = 1e3 * best(
            lambda: simulate(mdl, LAB, 0.3, 1e-3, dt_s=dt), 6 * REP)
base = model('v5b', spring_angle_unit='rad')
models = variants(base, 200)
for dt in (2e-3, 1e-3):
    for label, channels in (('kinematic', ['head_angle_rad', 'oc_x_m', 'oc_z_m']),
                            ('loads', ['head_angle_rad', 'oc_fx_sae_n'])):
        wall = best(lambda: simulate_many(models, LAB, 0.3, dt, dt_s=dt, channels=channels,
                                          on_failure='nan'), REP)
        fig[f'batch {label} dt {dt * 1e3:g} ms [CPU ms per sim]'] = 1e3 * wall / len(models)
fig['stepper advance [us]'] = best(stepper_replay(Stepper(base, dt_max_s=0.5e-3), LAB),
                                   REP) / 3000 * 1e6
print(json.dumps(fig))
"""


def export(rev, target):
    """Write the tree of ``rev`` into ``target`` (git archive)."""
    archive = subprocess.run(['git', '-C', ROOT, 'archive', rev], check=True,
                             capture_output=True).stdout
    subprocess.run(['tar', '-x', '-C', target], input=archive, check=True)


def probe(root, cache, rep):
    """Run the timing probe on the tree at ``root``; return its figures."""
    env = dict(os.environ, AB_ROOT=root, AB_BENCH=HERE, AB_REP=str(rep), NUMBA_CACHE_DIR=cache,
               PYTHONPATH=root)
    done = subprocess.run([sys.executable, '-c', PROBE], env=env, check=True,
                          capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main():
    """Alternate A (the revision) and B (this tree); print the best figures and ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rev', required=True, help='git revision to compare against (A)')
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--rep', type=int, default=3, help='repetitions inside a round')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tree_a = os.path.join(tmp, 'a')
        os.makedirs(tree_a)
        export(args.rev, tree_a)
        caches = {'A': os.path.join(tmp, 'cache_a'), 'B': os.path.join(tmp, 'cache_b')}
        roots = {'A': tree_a, 'B': ROOT}
        for side in ('A', 'B'):      # compile (not timed)
            probe(roots[side], caches[side], 1)
        best = {'A': {}, 'B': {}}
        for _ in range(args.rounds):
            for side in ('A', 'B'):
                for key, value in probe(roots[side], caches[side], args.rep).items():
                    best[side][key] = min(best[side].get(key, value), value)
    print(f'A = {args.rev}, B = this tree; best of {args.rounds} alternating rounds, load '
          f'average now {os.getloadavg()[0]:.2f}')
    for key in best['A']:
        a = best['A'][key]
        b = best['B'][key]
        print(f'   {key}: A {a:.3f}  B {b:.3f}  B/A {b / a:.3f}')


if __name__ == '__main__':
    main()
