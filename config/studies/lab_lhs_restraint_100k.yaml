# The 100k-run study of issue 16: the LAB sled pulse STAND-IN's half-sine (12 g peak, made
# by this project; the paper's Figure 3b pulse is unpublished, docs/pulses.md) with its
# delta-V varied around the stand-in's 10 km/h, and the passive default head restraint
# (config/restraints/passive_default.yaml; its stiffness is illustrative), ENM-2D V5B on
# the rigid seat ride. A Latin hypercube over the restraint's
# backset, height and stiffness and the pulse's severity; the ranges are illustrative design
# ranges, not measured scatter. 300 ms at 1 ms output: the criteria come from a 1 kHz
# record (HIC windows and NIC times to the millisecond), ten times cheaper per run than
# the 0.1 ms studies; bench/bench_sweep.py --big-study runs it with wall time and peak
# memory (README "Measured figures").
#   enm2d sweep config/studies/lab_lhs_restraint_100k.yaml --out build/sweep_100k
name: lab-lhs-restraint-100k
model: v5b
pulse: half_sine:peak_g=12,delta_v_kmh=10
restraint: passive_default
simulation: {duration_ms: 300, output_ms: 1.0}
factors:
  restraint.backset_mm: {min: 20, max: 100}
  restraint.height_mm: {min: -40, max: 60}
  restraint.k_npm: {min: 20000, max: 180000, scale: log}
  pulse.delta_v_kmh: {min: 7, max: 14}
design: {kind: lhs, runs: 100000, seed: 2026}
chunk_size: 500
report: {tradeoff: [nic, nkm_max], rank_by: nic}
