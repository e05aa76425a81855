# Active head restraint timing against backset, in the LAB stand-in's seat: the actuation
# delay and travel time of the active restraint (config/active_restraints/default.yaml,
# NECK-PRO-like stroke, timing illustrative) x the backset of the restraint it moves
# (passive_default) x the seat-back's compliance (the foam of the LAB rigid-seat stand-in,
# config/seats/lab_rigid_seat.yaml; illustrative), ENM-2D V1 under the LAB stand-in pulse.
# 54 runs of 200 ms, each a closed loop stepped sample by sample (10 kHz), as the ROS closed
# loop with enm2d_active_head_restraint runs it. The law senses T1's x-acceleration (as the
# node does): with a seat model T1 lags the sled, so the law triggers later than a sensor on
# the seat would (about 23 ms instead of 4 ms with this seat and 2 g threshold).
# The seat factor comes first: the grid varies it slowest, so a chunk's runs share one seat
# (one torso integration per chunk).
#   enm2d sweep config/studies/active_restraint_seat.yaml --out build/sweep_active
#   enm2d sweep-report build/sweep_active
name: active-restraint-seat
model: v1
pulse: lab_standin
restraint: passive_default
active_restraint: default
seat: lab_rigid_seat
simulation: {duration_ms: 200, output_ms: 0.1}
factors:
  seat.seat.foam.force_at_10mm_n: {levels: [250.0, 500.0, 1000.0]}
  active_restraint.delay_ms: {min: 0, max: 20, points: 3}
  active_restraint.travel_ms: {levels: [10.0, 20.0]}
  restraint.backset_mm: {min: 30, max: 90, points: 3}
design: {kind: grid}
chunk_size: 9
report: {tradeoff: [nic, nkm_max], rank_by: nic}
