kind: adapter_profile
spec_version: 1
name: mrscore_sim
stack: "mrscore's reference simulator (pybullet)"
description: >
  The reference simulator writes a RunLog directly: ground-truth and estimated trajectories
  of every robot, per-robot and merged map snapshots with first-known times, events, and the
  setup id and hash. A RunLog needs no conversion and is scored as it is; this profile only
  documents that and lets a submission bundle name its adapter uniformly. The clock is the
  simulation time.
native_runlog: true
clock: header
