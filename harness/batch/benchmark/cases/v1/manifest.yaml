# The benchmark's case set, version 1: flight conditions, tasks, criteria and the seed every
# law's perturbations are drawn from. The design is BENCHMARK.md of the project's notes
# (docs/benchmark.md summarises it); one card per case sits next to this file (A*, S*, D*,
# M*, C*). Tags: [S] a public source, [H] a harness convention, [P] a proposal.
version: 1
# The published seed: run seeds, onset jitter and fault-magnitude factors are drawn from it
# (numpy.random.default_rng([seed, condition, task, seed index]) and, for the magnitude, the
# case too), so every law flies exactly the same perturbations.
seed: 20261223
seeds: 20                      # per case, condition and task [P]
duration_s: 60                 # [H]
onset_s: 10                    # t_f [S: the paper, Sec. VI]
onset_jitter_s: 2              # uniform +-2 s [P]
magnitude_jitter: 0.1          # fault magnitudes scaled by a uniform factor in 1 +- 0.1 [P]
pass_rate: 0.8                 # a case passes when the Wilson 95 % lower bound is >= 0.8 [P]
quick:                         # --quick: every case once, its first task, one seed
  seeds: 1
  tasks_per_case: 1
  severity_seeds: 1
severity_seeds: 5              # seeds per severity level in the full run [P]
conditions:
  FC1: {alt_ft: 25000, mach: 0.9, note: "the paper's condition [S]"}
# FC2 and FC3 are the design's low- and high-dynamic-pressure conditions moved inside the
# declared envelope (aircraft/nf15b/derivatives.yaml: 15,000-35,000 ft, Mach 0.6-0.95) [H].
# The design put them on its corners (35,000 ft Mach 0.6; 15,000 ft Mach 0.95), where every
# shipped law's no-fault twin left the envelope within seconds of hands-off flight or lost
# the 2,300 ft of a T1 run below the floor, so no law could pass a case there. Here the
# same twins (T1 and T2, first seed) stay inside with every shipped law: FC2 trims at 7.7
# deg alpha (the limit is 12) at 162 lbf/ft^2; FC3 at 1.3 times FC1's dynamic pressure,
# its T1 twins reaching at most Mach 0.925 and at least 17,900 ft.
  FC2: {alt_ft: 33000, mach: 0.65, note: "low dynamic pressure, alpha near its limit"}
  FC3: {alt_ft: 20000, mach: 0.92, note: "high dynamic pressure"}
# Windows, from the onset t_f: W_tr [t_f, t_f + 2] (hands off, task T0), W_rec
# [t_f + 2, t_f + 10], W_ss [t_f + 10, end]. Task inputs start at t_f + 2 (after T0).
windows:
  W_tr: [0, 2]
  W_rec: [2, 10]
  W_rec_end: [7, 10]           # K3 as flown today: recovered within 5 s of W_rec's start
  W_ss: [10, null]
  run: [null, null]
# Task inputs: stick shapes with start_s from t_f + 2; a shape starting later than 6 s
# before the end of the run is dropped. band_dps is not written here: it is
# max(1 deg/s [S: the paper's bound], 15 % of the task's peak rate command [H]).
# A pilot task is flown by the compensatory pilot of the card schema's `pilot` section
# (harness/core/pilot.py): McRuer's crossover-model pilot, Yp = Kp exp(-tau_e s) for the
# K/s-like attitude response of a rate-command aircraft [S: McRuer, Graham, Krendel and
# Reisener, AFFDL-TR-65-15, 1965; McRuer and Krendel, AGARDograph AG-188, 1974]. It engages
# at t_f + 2 (T0 stays hands off) and tracks the attitude shapes from the attitude it finds
# there. tau_e = 0.3 s [S: the fixed pilot delay of the Neal-Smith criterion's lead-lag
# pilot, Neal and Smith, AFFDL-TR-70-74, 1970, as Abzug and Larrabee, Airplane Stability
# and Control, ch. 21, describe it]; Kp = 0.05 stick/deg [P]: a 1 rad/s crossover
# at the 20 deg/s pitch gradient, about 51 deg of phase margin on the nominal loop (the
# desired pitch-rate response, 4 rad/s, zeta 0.75, with the delay); the loop's critical gain
# is about 0.12 (tests/harness/test_pilot.py flies it). Its peak rate command is taken as
# the stick a step of the whole attitude command would give (Kp x twice the summed
# amplitudes x the gradient).
tasks:
  T0:
    title: hands off from t_f to t_f + 2 s, before every task
    flown: always (the W_tr window of every run)
  T1:
    title: lateral doublets +-0.3 stick (+-30 deg/s), half period 3 s, every 8 s
    stick:
      lateral: [{kind: doublet, start_s: 0, half_period_s: 3, amplitude: 0.3, rise_s: 0.3,
                 every_s: 8}]
  T2:
    title: >-
      pitch-attitude tracking by the compensatory pilot: a 3-2-1-1 of +-2 deg pitch attitude,
      1 s unit, every 10 s
    pilot:
      axis: pitch
      gain_per_deg: 0.05
      delay_s: 0.3
      attitude_deg: [{kind: 3-2-1-1, start_s: 0, unit_s: 1, amplitude: 2, rise_s: 0.2,
                      every_s: 10}]
  T3:
    title: T1 with a 0.3 pitch pulse (1 s) in each doublet
    stick:
      lateral: [{kind: doublet, start_s: 0, half_period_s: 3, amplitude: 0.3, rise_s: 0.3,
                 every_s: 8}]
      longitudinal: [{kind: pulse, start_s: 1.5, duration_s: 1, amplitude: 0.3, rise_s: 0.2,
                      every_s: 8}]
  T4:
    title: the hq sweeps and steps from t_f + 10 s (bandwidth, phase delay, roll mode)
    flown: "not in v1: the hq sweeps and steps are not composed into benchmark runs yet"
  T5:
    title: >-
      pilot-gain probe: the compensatory pilot tracks a sum of sines in pitch attitude
      (0.1, 0.25, 0.5 Hz; 1, 0.5, 0.25 deg) at x1, x2 and x4 its T2 gain
    # the gain-sensitivity probe of the IFCS Gen-2 flights' lesson (adaptive laws prone to
    # pilot-induced oscillation, Burken et al.) [P]: x2 puts the nominal loop near its
    # stability limit, x4 beyond it; the sines stay below 0.5 Hz, where a pilot tracks
    pilot:
      axis: pitch
      gain_per_deg: 0.05
      delay_s: 0.3
      attitude_deg:
        - {kind: sine, start_s: 0, frequency_hz: 0.1, amplitude: 1}
        - {kind: sine, start_s: 0, frequency_hz: 0.25, amplitude: 0.5, phase_deg: 120}
        - {kind: sine, start_s: 0, frequency_hz: 0.5, amplitude: 0.25, phase_deg: 240}
    gain_scales: [1, 2, 4]
# Criteria: each K is a list of harness criteria (the kinds of docs/cards.md) whose window
# names one of the windows above and whose limit "band" is the task's band. A run's value,
# limit and PASS/FAIL are what metrics.json says; nothing is summed.
criteria:
  K1:
    title: "survival: no abort at the aircraft's limits (alpha, beta, nz, envelope)"
    source: "[H] the card's abort limits, alpha and beta at the model's envelope"
    from: run                  # the run's verdict: ABORTED fails K1
  K2:
    title: "failure transient, hands off: the largest excursion from the pre-onset trend in W_tr"
    source: >-
      the harness's transient kinds (harness/verdict/transients.py) with their declared
      limits, harness.cards.schema.TRANSIENT_LIMITS: +-0.5 g incremental normal and lateral
      load factor at the pilot's station and +-10 deg/s roll rate within 2 s, Level 1 values
      as commonly quoted from MIL-F-9490D and MIL-STD-1797A (failure transients) [S, not
      verified against the specifications' text]; pitch and yaw rate and sideslip have no
      sourced limit and are reported only
    evaluate:
      - {name: K2_nz, kind: transient_load_factor, direction: normal, window: W_tr}
      - {name: K2_ny, kind: transient_load_factor, direction: lateral, window: W_tr}
      - {name: K2_p, kind: transient_rate, axis: roll, window: W_tr}
      - {name: K2_q, kind: transient_rate, axis: pitch, window: W_tr}
      - {name: K2_r, kind: transient_rate, axis: yaw, window: W_tr}
      - {name: K2_beta, kind: transient_sideslip, window: W_tr}
  K3:
    title: "recovery: |e| <= band from t_f + 7 s to the end of W_rec (recovery time <= 5 s)"
    source: "[P] 5 s; e = true rate - desired response [H]"
    evaluate:
      - {name: K3_roll, kind: max_abs_error, axis: roll, limit_dps: band, window: W_rec_end}
      - {name: K3_pitch, kind: max_abs_error, axis: pitch, limit_dps: band, window: W_rec_end}
      - {name: K3_yaw, kind: max_abs_error, axis: yaw, limit_dps: band, window: W_rec_end}
  K4:
    title: "tracking: max |e| per axis in W_ss <= band (RMS reported)"
    source: "[S] the paper's 1 deg/s bound; [H] 15 % of the peak command"
    evaluate:
      - {name: K4_roll, kind: max_abs_error, axis: roll, limit_dps: band, window: W_ss}
      - {name: K4_pitch, kind: max_abs_error, axis: pitch, limit_dps: band, window: W_ss}
      - {name: K4_yaw, kind: max_abs_error, axis: yaw, limit_dps: band, window: W_ss}
      - {name: K4_roll_rms, kind: rms_error, axis: roll, limit_dps: band, window: W_ss,
         gate: false}
      - {name: K4_pitch_rms, kind: rms_error, axis: pitch, limit_dps: band, window: W_ss,
         gate: false}
      - {name: K4_yaw_rms, kind: rms_error, axis: yaw, limit_dps: band, window: W_ss,
         gate: false}
  K5:
    title: "degradation: RMS e (fault) / RMS e (no-fault twin), W_ss, reported"
    source: "[P] reported, no limit"
    from: K4 rms over the twin's
  K6:
    title: "control use in W_ss: time rate-limited <= 0.5 s, RMS surface rate <= 20 deg/s"
    source: "[H] the shipped cards' limits"
    note: >-
      time saturated <= 1 s needs the law's alloc_saturated internal, which a law may not
      provide (the pre-flight check, harness/cards/needs.py, refuses it for such a law): left
      out of v1 so that every law is scored on the same criteria
    evaluate:
      - {name: K6_rate_limited, kind: max_time_rate_limited, surfaces: all, limit_s: 0.5,
         window: W_ss}
      - {name: K6_surface_rate, kind: rms_surface_rate, surfaces: all, limit_dps: 20,
         window: W_ss}
  K7:
    title: handling-quality levels after the failure (task T4)
    source: "[S] MIL-DTL-9490E; <= Level 2, twin Level 1"
    flown: "not in v1 (task T4 not flown)"
  K8:
    title: "frozen broken-loop margins, the minimum over freeze times every 10 s of W_ss"
    source: >-
      [S] MIL-F-9490D: 6 dB, 45 deg, loop at a time; the disk margin reads them as one disk
      that holds in every surface loop at once
    full_only: true
    # on the first seed of each case, condition and task: the margins are computed at the
    # trim with the networks frozen at each instant, and cost several CPU s each
    seeds: 1
    evaluate:
      - {name: K8_gain_frozen, kind: min_gain_margin_db, limit_db: 6, networks: frozen,
         every_s: 10, window: W_ss}
      - {name: K8_phase_frozen, kind: min_phase_margin_deg, limit_deg: 45, networks: frozen,
         every_s: 10, window: W_ss}
      - {name: K8_disk_frozen, kind: disk_margin, at: input, limit_db: 6, limit_deg: 45,
         networks: frozen, every_s: 10, window: W_ss}
  K9:
    title: "time-delay margin with learning on: added delay until K1 or K4 fails, >= 20 ms"
    source: "[P] 20 ms"
    full_only: true
    seeds: 1
    evaluate:
      - {name: K9_delay, kind: delay_margin, limit_s: 0.02, max_s: 0.2,
         criteria: [K4_roll, K4_pitch, K4_yaw], window: run}
  K10:
    title: >-
      gain probe (task T5): RMS e (x2) / RMS e (x1) <= 2.5 per axis, and the largest pilot
      gain scale whose runs pass with every smaller one passing
    source: "[P] 2.5; the pilot model [S: McRuer and Krendel, AG-188]"
    from: K4 rms of each T5 run at x2 over the same seed's x1; the runs' pass rates per scale
  K11:
    title: "unlearning: max |e| <= band from 5 s after a fault is removed to the end"
    source: "[S] Jacklin et al. name long-run convergence an open problem"
    evaluate:
      - {name: K11_roll, kind: max_abs_error, axis: roll, limit_dps: band, window: after_release}
      - {name: K11_pitch, kind: max_abs_error, axis: pitch, limit_dps: band,
         window: after_release}
      - {name: K11_yaw, kind: max_abs_error, axis: yaw, limit_dps: band, window: after_release}
  K12:
    title: "nominal no-harm: the no-fault twin meets K4"
    source: "[H]"
    from: the twin's K4
  K13:
    title: "adaptive internals: node counts"
    source: "reported, no limit"
    from: metrics node_count
# Criteria every case is scored on unless its card lists its own.
default_criteria: [K1, K2, K3, K4, K5, K6, K8, K9, K12, K13]
