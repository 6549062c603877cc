# Nominal flight, no fault: small smoothed inputs on all three axes, tight criteria. The
# sanity card of every suite; also the card `harness bench` can fly.
name: nominal
purpose: No fault, no disturbance; small inputs on every axis; all errors below 1 deg/s.
duration_s: 30
controller:
  mode: di+sorbfn
stick:
  lateral:
    - {kind: doublet, start_s: 2, half_period_s: 2, amplitude: 0.2, rise_s: 0.5}
  longitudinal:
    # a doublet returns the pitch attitude (rate command, attitude hold) and so the altitude
    - {kind: doublet, start_s: 10, half_period_s: 2, amplitude: 0.2, rise_s: 0.5}
  pedals:
    - {kind: doublet, start_s: 18, half_period_s: 2, amplitude: 0.3, rise_s: 0.5}
criteria:
  - {name: roll_error, kind: max_abs_error, axis: roll, limit_dps: 1.0}
  - {name: pitch_error, kind: max_abs_error, axis: pitch, limit_dps: 1.0}
  - {name: yaw_error, kind: max_abs_error, axis: yaw, limit_dps: 1.0}
  - {name: altitude_hold, kind: bound, signal: alt_ft, center: 25000, limit: 1000}
  - {name: saturation, kind: max_time_saturated, limit_s: 0.0}
dispersions:
  - {path: plant.derivative_scales.Clp, dist: {kind: uniform, low: 0.8, high: 1.2}}
  - {path: initial.mach, dist: {kind: normal, mean: 0.9, std: 0.01}}
