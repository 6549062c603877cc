# Section VI of the paper (Shankar, Yedavalli, Burken, SORBFN) on our JSBSim NF-15B:
# three scenarios, each flown with dynamic inversion alone (di), DI plus the fixed 36-node RBF
# network (di+rbf) and DI plus the self-organizing network starting from zero nodes
# (di+sorbfn). `harness regress --suite paper --out DIR` runs the nine runs in parallel.
#
# Expectations gate the exit code: a run marked PASS must pass. Runs the paper says degrade
# are marked ANY: whether they degrade is a claim below, checked by the numbers (tracking
# errors over the cards' criteria windows, node counts), not a gate.
# The controllers' free parameters are the same in every scenario (the cards set none).
name: paper
description: >-
  Paper Sec. VI reproduced: right stabilator locked 10 deg below trim (VI.A), a sinusoidal
  rolling-moment disturbance (VI.B), and a wrong Clp in the inversion model with a saturating
  roll-rate demand (VI.C), each with di, di+rbf and di+sorbfn.
runs:
  - card: roll_doublet_stab_lock
    id: stab_lock
    controllers: [di, di+rbf, di+sorbfn]
    expect: {di: ANY}
  - card: roll_disturbance_sine
    id: disturbance
    controllers: [di, di+rbf, di+sorbfn]
    expect: {di: ANY, di+rbf: ANY}
  - card: roll_clp_error
    id: clp_error
    controllers: [di, di+rbf, di+sorbfn]
    expect: {di: ANY, di+rbf: ANY}
claims:
  - text: DI alone degrades badly under the stabilator failure.
    source: paper, Sec. VI.A
    checks:
      - "stab_lock/di: err_roll_dps > 1"
      - "stab_lock/di: err_roll_dps > 2 * stab_lock/di+sorbfn: err_roll_dps"
      - "stab_lock/di: err_roll_dps > 2 * stab_lock/di+rbf: err_roll_dps"
  - text: The fixed RBF and the SORBFN both recover from the stabilator failure.
    source: paper, Sec. VI.A
    checks:
      - "stab_lock/di+rbf: err_max_dps < 1"
      - "stab_lock/di+sorbfn: err_max_dps < 1"
  - text: >-
      Under the stabilator failure the SORBFN uses fewer than 15 nodes per axis and has a
      smaller maximum error than the fixed RBF.
    source: paper, Sec. VI.A
    checks:
      - "stab_lock/di+sorbfn: nodes_max < 15"
      - "stab_lock/di+sorbfn: err_max_dps < stab_lock/di+rbf: err_max_dps"
  - text: >-
      Under the rolling-moment disturbance the SORBFN gets below 1 deg/s while the fixed RBF
      stays near 4 deg/s.
    source: paper, Sec. VI.B
    checks:
      - "disturbance/di+sorbfn: err_roll_dps < 1"
      - "disturbance/di+rbf: err_roll_dps > 2"
  - text: Under the Clp error the fixed RBF loses tracking while the SORBFN tracks.
    source: paper, Sec. VI.C
    checks:
      - "clp_error/di+rbf: err_roll_dps > 1"
      - "clp_error/di+sorbfn: err_max_dps < 1"
