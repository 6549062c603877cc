# Paper Sec. VI.C style: the dynamic-inversion (onboard) model carries a wrong roll damping
# derivative Clp while the plant keeps the true one; a large roll-rate demand from 5 s to 10 s
# drives the ailerons into their limits so pseudo-control hedging matters.
# The demand (150 deg/s) is sized from the model's aileron authority at 25,000 ft, Mach 0.9;
# the run's `saturation` criterion reports how long the allocation actually saturates.
name: roll_clp_error
purpose: >-
  Onboard-model error: Clp at half its true value in the inversion model; a saturating
  roll-rate demand from 5 s to 10 s; tracking error below 1 deg/s once the demand is over.
duration_s: 30
controller:
  mode: di+sorbfn
  onboard_model_scales: {Clp: 0.5}
rate_commands:
  p_dps:
    - {kind: pulse, start_s: 5, duration_s: 5, amplitude: 150, rise_s: 0.3}
    - {kind: doublet, start_s: 18, half_period_s: 3, amplitude: 30, rise_s: 0.5}
criteria:
  - {name: roll_error, kind: max_abs_error, axis: roll, limit_dps: 1.0,
     window: {start_s: 13}}
  - {name: yaw_error, kind: max_abs_error, axis: yaw, limit_dps: 1.0,
     window: {start_s: 13}}
  - {name: saturation, kind: max_time_saturated, limit_s: 5.0,
     window: {start_s: 5, end_s: 10.5}}
  - {name: roll_nodes, kind: max_node_count, axis: roll, limit: 15}
