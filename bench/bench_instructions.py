"""Instructions the core runs: this tree against a git revision, counted by callgrind.

    PYTHONPATH=. python bench/bench_instructions.py [--rev caca7d1] [--rep 2]

Why: on the shared 2-core machine wall and even CPU times move by more than the few per cent
a kernel change costs (bench_ab.py); the number of instructions a workload executes does not
depend on the load. Each tree gets its own numba cache and is first run natively (that
compiles the kernels); the counted run under valgrind must load the same machine code, so
both runs name the host CPU to numba explicitly (valgrind reports another CPU, for which
numba would compile other code). Only the workloads are counted: a start/stop request
(callgrind.h, through a small C library built here) brackets them, one dump per workload.
The workloads are those of bench_ab.py (300 ms LAB runs, a batch of V5B variants on one
thread, the Stepper at 10 kHz), plus a V5B run with the default head restraint in contact.
Prints the instructions of each workload per tree and the ratio B / A (B = this tree).
Needs valgrind, its callgrind.h and a C compiler (says so and exits 0 without them); takes
some minutes per tree. The default revision is the core before the force-element seam
(issue 12: its figures may not get worse by more than 5 %).
"""

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from bench_ab import ROOT, export  # noqa: E402

WORKLOADS = ('run v1 rad 0.001', 'run v5b rad 0.001', 'run v5b deg 0.0005',
             'batch kinematic 0.002', 'batch loads 0.001', 'stepper',
             'restraint v5b deg 0.0005')

CLIENT = r"""
#include <valgrind/callgrind.h>
void start(void) { CALLGRIND_START_INSTRUMENTATION; }
void dump(const char *label) { CALLGRIND_DUMP_STATS_AT(label); }
"""

PROBE = r"""
import ctypes, os, sys
root = os.environ['IC_ROOT']
sys.path.insert(0, root)
sys.path.insert(1, os.environ['IC_BENCH'])
from core_workloads import stepper_replay, variants
from enm2d_ros.core.parameters import load_model
from enm2d_ros.core.pulses import lab_standin_pulse
from enm2d_ros.core.simulate import Stepper, simulate, simulate_many
from enm2d_ros.core.t1_motion import SeatRideMotion
lab = SeatRideMotion(lab_standin_pulse())
config = os.path.join(root, 'config')


def workload(kind, *args):
    if kind in ('run', 'restraint'):
        name, unit, dt = args[0], args[1], float(args[2])
        mdl = load_model(os.path.join(config, 'models', name + '.yaml'), spring_angle_unit=unit)
        if kind == 'restraint':         # not in a tree before the head restraint
            from enm2d_ros.core.restraint import load_restraint
            mdl = mdl.with_restraint(load_restraint(
                os.path.join(config, 'restraints', 'passive_default.yaml')))
        return lambda: simulate(mdl, lab, 0.3, 1e-3, dt_s=dt)
    base = load_model(os.path.join(config, 'models', 'v5b.yaml'), spring_angle_unit='rad')
    if kind == 'batch':
        dt = float(args[1])
        models = variants(base, 20)
        channels = (['head_angle_rad', 'oc_x_m', 'oc_z_m'] if args[0] == 'kinematic'
                    else ['head_angle_rad', 'oc_fx_sae_n'])
        return lambda: simulate_many(models, lab, 0.3, dt, dt_s=dt, channels=channels,
                                     on_failure='nan')
    return stepper_replay(Stepper(base, dt_max_s=0.5e-3), lab)


labels, funcs = [], []
for label in os.environ['IC_WORKLOADS'].split(','):
    try:
        funcs.append(workload(*label.split()))
        labels.append(label)
    except ImportError:
        pass
for func in funcs:
    func()                      # compiled (first tree run) or loaded from the cache
client = os.environ.get('IC_CLIENT')
if client:
    lib = ctypes.CDLL(client)
    lib.start()
    for label, func in zip(labels, funcs):
        lib.dump(b'before')
        for _ in range(int(os.environ['IC_REP'])):
            func()
        lib.dump(label.encode())
"""


def host_cpu():
    """Return numba's CPU name and feature string of this machine (as numba detects them)."""
    import llvmlite.binding as llvm
    return llvm.get_host_cpu_name(), llvm.get_host_cpu_features().flatten()


def count(root, cache, client, out, rep):
    """Run the probe natively (compile) and under callgrind; return {workload: instructions}."""
    name, features = host_cpu()
    # valgrind runs the interpreter itself (a venv's python is a symlink it cannot follow),
    # given this environment's packages on the path
    python = os.path.realpath(sys.executable)
    path = os.pathsep.join([root] + [p for p in sys.path if 'site-packages' in p])
    env = dict(os.environ, IC_ROOT=root, IC_BENCH=HERE, IC_REP=str(rep),
               IC_WORKLOADS=','.join(WORKLOADS), NUMBA_CACHE_DIR=cache,
               NUMBA_NUM_THREADS='1', NUMBA_CPU_NAME=name, NUMBA_CPU_FEATURES=features,
               PYTHONPATH=path, PYTHONHASHSEED='0')
    subprocess.run([python, '-c', PROBE], env=env, check=True)
    subprocess.run(['valgrind', '--tool=callgrind', '--instr-atstart=no',
                    f'--callgrind-out-file={out}.%p', python, '-c', PROBE],
                   env=dict(env, IC_CLIENT=client), check=True, capture_output=True)
    counts = {}
    for path in glob.glob(out + '.*'):
        with open(path) as f:
            text = f.read()
        trigger = re.search(r'^desc: Trigger: Client Request: (.*)$', text, re.M)
        total = re.search(r'^(?:summary|totals): (\d+)', text, re.M)
        if trigger and total and trigger.group(1) in WORKLOADS:
            counts[trigger.group(1)] = int(total.group(1))
    return counts


def main():
    """Count A (the revision) and B (this tree), both under callgrind at once; print ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rev', default='caca7d1',
                        help='git revision to compare against (A; default: before the seam)')
    parser.add_argument('--rep', type=int, default=2, help='repetitions of each workload')
    args = parser.parse_args()
    missing = [tool for tool in ('valgrind', 'cc') if shutil.which(tool) is None]
    if missing or not os.path.exists('/usr/include/valgrind/callgrind.h'):
        print('bench_instructions: needs valgrind, valgrind/callgrind.h and cc; skipped')
        return
    from concurrent.futures import ThreadPoolExecutor
    with tempfile.TemporaryDirectory() as tmp:
        tree_a = os.path.join(tmp, 'a')
        os.makedirs(tree_a)
        export(args.rev, tree_a)
        client = os.path.join(tmp, 'client.so')
        source = os.path.join(tmp, 'client.c')
        with open(source, 'w') as f:
            f.write(CLIENT)
        subprocess.run(['cc', '-O2', '-shared', '-fPIC', '-o', client, source], check=True)
        with ThreadPoolExecutor(2) as pool:
            jobs = {side: pool.submit(count, root, os.path.join(tmp, 'cache_' + side), client,
                                      os.path.join(tmp, 'cg_' + side), args.rep)
                    for side, root in (('A', tree_a), ('B', ROOT))}
            counts = {side: job.result() for side, job in jobs.items()}
    print(f'A = {args.rev}, B = this tree; instructions of {args.rep} repetitions per workload')
    for key in WORKLOADS:
        a = counts['A'].get(key)
        b = counts['B'].get(key)
        if a is None or b is None:
            print(f'   {key}: not run by both trees (A {a}, B {b})')
            continue
        print(f'   {key}: A {a:,}  B {b:,}  B/A {b / a:.4f}')


if __name__ == '__main__':
    main()
