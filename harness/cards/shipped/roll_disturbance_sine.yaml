# Paper Sec. VI.B style: a sinusoidal disturbance enters through the rolling moment while the
# pilot flies ramped roll steps.
name: roll_disturbance_sine
purpose: >-
  Disturbance rejection: a 0.5 Hz sinusoidal rolling moment of 20,000 lbf*ft from 5 s on;
  roll and yaw tracking error below 1 deg/s after a 10 s convergence window.
duration_s: 60
controller:
  mode: di+sorbfn
stick:
  lateral:
    # Ramped roll steps: 0.2 stick (20 deg/s) on and off with 1 s ramps.
    - {kind: pulse, start_s: 15, duration_s: 6, amplitude: 0.2, rise_s: 1.0}
    - {kind: pulse, start_s: 35, duration_s: 6, amplitude: -0.2, rise_s: 1.0}
disturbances:
  - id: roll_sine
    axis: roll
    shape: sine
    amplitude_lbsft: 20000
    frequency_hz: 0.5
    start_s: 5
criteria:
  - {name: roll_error, kind: max_abs_error, axis: roll, limit_dps: 1.0,
     window: {start_s: {from: "fault:roll_sine", offset_s: 10}}}
  - {name: yaw_error, kind: max_abs_error, axis: yaw, limit_dps: 1.0,
     window: {start_s: {from: "fault:roll_sine", offset_s: 10}}}
  - {name: roll_nodes, kind: max_node_count, axis: roll, limit: 15}
