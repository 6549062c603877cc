# NF-15B (NASA 837, canards) linear 6-DOF derivative table at 25,000 ft, Mach 0.9.
#
# SOURCE OF TRUTH for the JSBSim model aircraft/nf15b/nf15b.xml, which is generated from this
# file by `python -m aircraft.build` (check with `python -m aircraft.build --check`).
# Never edit the XML by hand; edit this table and regenerate.
#
# Every number has `value`, `unit` and `source` (a key of `sources:` plus detail). A number
# that is a modelling choice (no public data, or data adapted) has `modelling_choice: <reason>`.
#
# Conventions (JSBSim body axes, see DESIGN.md):
# - positive deflection = trailing edge down (ailerons, stabilators, canards);
#   rudder positive = trailing edge left (nose-left yawing moment, Cn < 0).
# - moment coefficients are BODY-axis (JSBSim ROLL/PITCH/YAW), force coefficients are wind-axis
#   lift, drag and side force (JSBSim LIFT/DRAG/SIDE). Source data are stability-axis; at the
#   trim alpha (about 2 deg) the body/stability difference is below 0.1 % of each coefficient
#   (cos 2 deg = 0.9994) apart from small cross-terms: modelling choice, table taken as body axis.
# - rate derivatives are per rad of pb/2V, qc/2V, rb/2V, alphadot c/2V.
# - the model is linear in alpha, beta, p, q, r and every surface deflection about zero:
#   C = C0 + C_alpha*alpha + ... (alpha, beta and deflections absolute, in rad).
# - products of inertia: Ixz = integral of x*z dm (inertia tensor [[Ixx,0,-Ixz],[0,Iyy,0],
#   [-Ixz,0,Izz]]), as published.
# - per-surface sign: "left"/"right" values carry the sign of that one surface's effect; a
#   differential source derivative (per rad of antisymmetric deflection of both surfaces) is
#   split evenly, half to each side with opposite signs.

sources:
  morelli2009: >-
    Morelli, E. A. and Smith, M. S., "Real-Time Dynamic Modeling: Data Information
    Requirements and Flight-Test Results", J. Aircraft 46(6), 2009, Table 1 (NF-15B 837
    geometry and inertia); same geometry in NASA/TM-2003-212027 Table 1.
  tm2008: >-
    NASA/TM-2008-214634 (F-15B 836 flight estimates at 25,000 ft), figs. 12-13, digitized.
  tm2012: NASA/TM-2012-215978 (F-15B 836 mass properties, 37,426 lb).
  mcair: >-
    Production F-15 polynomial aerodynamics (McAir tables via AFIT/GAE/ENY/89D-01 and
    AFIT/GAE/ENY/92M-01), evaluated at Mach 0.6 / 20,000 ft, trim alpha 3.9 deg; lateral
    values are secants over +-5 deg.
  jsbsim_f15: stock JSBSim aircraft/f15/f15.xml coefficients near alpha = 0.
  scalera1999: Scalera, K. R., F-15 ACTIVE thesis, 1999, Table 2.1 (actuator limits and lags).
  paper: Shankar, Yedavalli, Burken, SORBFN adaptive flight control, Section V-VI.
  choice: modelling choice of this table (see modelling_choice).

condition:
  alt_ft: {value: 25000.0, unit: ft, source: paper}
  mach: {value: 0.9, unit: "1", source: paper}

geometry:
  wing_area_ft2: {value: 608.0, unit: ft^2, source: morelli2009}
  chord_ft: {value: 15.94, unit: ft, source: morelli2009}
  span_ft: {value: 42.70, unit: ft, source: morelli2009}

mass:
  weight_lbs:
    value: 37426.0
    unit: lbs
    source: tm2012
    modelling_choice: >-
      weight of F-15B 836 at its published inertia condition; the 837 weight matching the
      837 inertia set was not within public reach.
  fuel_lbs:
    value: 8000.0
    unit: lbs
    source: choice
    modelling_choice: >-
      part of the weight above carried as fuel in two tanks at the CG so the engines run; the
      harness freezes fuel burn (propulsion/fuel_freeze) to hold the design-point mass.
  cg_x_in:
    value: 0.0
    unit: in
    source: choice
    modelling_choice: >-
      structural origin placed at the CG; the aerodynamic reference point, tanks and thrust
      line are placed at the CG so the table's moment coefficients are moments about the CG.

inertia:
  ixx_slugft2: {value: 24830.0, unit: slug*ft^2, source: morelli2009}
  iyy_slugft2: {value: 196225.0, unit: slug*ft^2, source: morelli2009}
  izz_slugft2: {value: 216155.0, unit: slug*ft^2, source: morelli2009}
  ixz_slugft2: {value: -5329.0, unit: slug*ft^2, source: morelli2009}

# Actuators: position limits, rate limit, first-order lag (bandwidth) per surface type.
actuators:
  aileron:
    min: {value: -20.0, unit: deg, source: scalera1999}
    max: {value: 20.0, unit: deg, source: scalera1999}
    rate: {value: 100.0, unit: deg/s, source: scalera1999}
    lag: {value: 26.7, unit: rad/s, source: scalera1999}
  stab:
    min: {value: -29.0, unit: deg, source: scalera1999}
    max: {value: 15.0, unit: deg, source: scalera1999}
    rate: {value: 46.0, unit: deg/s, source: scalera1999}
    lag: {value: 26.7, unit: rad/s, source: scalera1999}
  rudder:
    min: {value: -30.0, unit: deg, source: scalera1999}
    max: {value: 30.0, unit: deg, source: scalera1999}
    rate: {value: 105.0, unit: deg/s, source: scalera1999}
    lag: {value: 22.7, unit: rad/s, source: scalera1999}
  canard:
    min:
      value: -35.0
      unit: deg
      source: choice
      modelling_choice: canard actuator data not in public reach; limits of the order of the 837's.
    max:
      value: 15.0
      unit: deg
      source: choice
      modelling_choice: canard actuator data not in public reach.
    rate:
      value: 40.0
      unit: deg/s
      source: choice
      modelling_choice: canard actuator data not in public reach.
    lag:
      value: 26.7
      unit: rad/s
      source: choice
      modelling_choice: taken equal to the stabilator lag (Scalera 1999).

# Canard schedule: canard command = gain(Mach) * alpha (both canards, symmetric). The canards
# are part of the base aerodynamics (paper, Sec. V), not a control input.
canard_schedule:
  mach:
    value: [0.6, 0.9, 1.2]
    unit: "1"
    source: choice
    modelling_choice: breakpoints of a simple Mach schedule.
  gain:
    value: [-0.8, -1.0, -0.6]
    unit: rad/rad
    source: choice
    modelling_choice: >-
      schedule not in public reach; the canards are driven to follow the local flow
      (trailing edge up by about alpha), i.e. nearly unloaded, as the 837's canards were
      scheduled with alpha and Mach. Gain -1 at the design point.

# Gyros and air-data sensors. Noise and bias are set at run time through the catalog
# properties (sensors/gyro-*/noise-radps, bias-radps); defaults are zero.
sensors:
  gyro_lag:
    value: 0.0
    unit: rad/s
    source: choice
    modelling_choice: >-
      ideal gyros by default (0 = no lag element); a nonzero value adds a first-order lag of
      that bandwidth to each rate gyro.

autothrottle:
  kp:
    value: 5.0
    unit: 1/Mach
    source: choice
    modelling_choice: PI autothrottle holding Mach; gains chosen for a slow, well damped speed loop.
  ki:
    value: 1.0
    unit: 1/(Mach*s)
    source: choice
    modelling_choice: see kp.

# Base (clean-aircraft) derivatives, per rad.
base:
  CL0:
    value: 0.0
    unit: "1"
    source: choice
    modelling_choice: zero-lift alpha taken as 0 (no public value at Mach 0.9); not tuned to trim.
  CLa: {value: 3.81, unit: 1/rad, source: mcair}
  CLq:
    value: 0.0
    unit: 1/rad
    source: choice
    modelling_choice: not found in public reach (DESIGN.md); neglected.
  CLadot:
    value: 0.0
    unit: 1/rad
    source: choice
    modelling_choice: not found in public reach (DESIGN.md); neglected.
  CD0:
    value: 0.025
    unit: "1"
    source: choice
    modelling_choice: typical F-15 transonic minimum drag; only sets the trim throttle.
  CDa:
    value: 0.2
    unit: 1/rad
    source: choice
    modelling_choice: linearized induced drag about the trim lift; only sets the trim throttle.
  CY0: {value: 0.0, unit: "1", source: choice, modelling_choice: symmetric aircraft.}
  CYb: {value: -0.0234, unit: 1/deg, source: mcair}
  CYp: {value: 0.136, unit: 1/rad, source: mcair}
  CYr: {value: 0.293, unit: 1/rad, source: mcair}
  Cl0: {value: 0.0, unit: "1", source: choice, modelling_choice: symmetric aircraft.}
  Clb: {value: -0.138, unit: 1/rad, source: mcair}
  Clp: {value: -0.252, unit: 1/rad, source: mcair}
  Clr: {value: 0.084, unit: 1/rad, source: mcair}
  Cm0:
    value: 0.0
    unit: "1"
    source: choice
    modelling_choice: >-
      zero-alpha pitching moment not in public reach; taken as 0 and NOT tuned to reproduce
      the paper's trim stabilator.
  Cma:
    value: -0.00758
    unit: 1/deg
    source: tm2008
    modelling_choice: flight estimate of F-15B 836 (no canards) at Mach 0.90 used for the 837.
  Cmq:
    value: -4.0
    unit: 1/rad
    source: mcair
    modelling_choice: midpoint of the McAir range -3.9 to -4.1 at Mach 0.6.
  Cmadot:
    value: -11.89
    unit: 1/rad
    source: jsbsim_f15
    modelling_choice: not found for the 837; stock JSBSim f15 fallback.
  Cn0: {value: 0.0, unit: "1", source: choice, modelling_choice: symmetric aircraft.}
  Cnb:
    value: 0.00361
    unit: 1/deg
    source: tm2008
    modelling_choice: flight estimate of F-15B 836 at Mach 0.906 used for the 837.
  Cnp: {value: -0.058, unit: 1/rad, source: mcair}
  Cnr: {value: -0.276, unit: 1/rad, source: mcair}

# Per-surface derivatives, per rad (or per deg where the source is per deg) of that one
# surface's deflection. Every surface has all six: CL CD CY Cl Cm Cn.
surfaces:
  aileron_left:
    CL: &ail_CL
      value: 0.05
      unit: 1/rad
      source: choice
      modelling_choice: small symmetric lift of one aileron (not in McAir set).
    CD: &zero_CD
      value: 0.0
      unit: 1/rad
      source: choice
      modelling_choice: deflection drag is quadratic; its linear term about zero deflection is 0.
    CY:
      value: -0.000075
      unit: 1/deg
      source: mcair
      modelling_choice: McAir CY_da -0.00015 /deg split evenly, same sign as the roll effect.
    Cl:
      value: 0.00029
      unit: 1/deg
      source: mcair
      modelling_choice: McAir Cl_da 0.00058 /deg (left TED rolls right) split evenly.
    Cm: &ail_Cm
      value: -0.01
      unit: 1/rad
      source: choice
      modelling_choice: small nose-down moment of one aileron TED (hinge aft of CG).
    Cn:
      value: 0.0000335
      unit: 1/deg
      source: mcair
      modelling_choice: McAir Cn_da 0.000067 /deg split evenly, source sign kept.
  aileron_right:
    CL: *ail_CL
    CD: *zero_CD
    CY:
      value: 0.000075
      unit: 1/deg
      source: mcair
      modelling_choice: mirror of aileron_left.
    Cl:
      value: -0.00029
      unit: 1/deg
      source: mcair
      modelling_choice: mirror of aileron_left (right TED rolls left).
    Cm: *ail_Cm
    Cn:
      value: -0.0000335
      unit: 1/deg
      source: mcair
      modelling_choice: mirror of aileron_left.
  stab_left:
    CL: &stab_CL
      value: 0.2025
      unit: 1/rad
      source: mcair
      modelling_choice: McAir CL_de 0.405 /rad (both stabilators) split evenly.
    CD: *zero_CD
    CY:
      value: -0.00082
      unit: 1/deg
      source: mcair
      modelling_choice: McAir CY_dds -0.00164 /deg (differential stabilator) split evenly.
    Cl:
      value: 0.000355
      unit: 1/deg
      source: mcair
      modelling_choice: McAir Cl_dds 0.00071 /deg split evenly (left TED rolls right).
    Cm: &stab_Cm
      value: -0.2045
      unit: 1/rad
      source: mcair
      modelling_choice: McAir Cm_de -0.409 /rad (both stabilators) split evenly.
    Cn:
      value: 0.0003
      unit: 1/deg
      source: mcair
      modelling_choice: McAir Cn_dds 0.00060 /deg split evenly, source sign kept.
  stab_right:
    CL: *stab_CL
    CD: *zero_CD
    CY:
      value: 0.00082
      unit: 1/deg
      source: mcair
      modelling_choice: mirror of stab_left.
    Cl:
      value: -0.000355
      unit: 1/deg
      source: mcair
      modelling_choice: mirror of stab_left (right TED rolls left).
    Cm: *stab_Cm
    Cn:
      value: -0.0003
      unit: 1/deg
      source: mcair
      modelling_choice: mirror of stab_left.
  rudder_left:
    CL: &zero_CL
      value: 0.0
      unit: 1/rad
      source: choice
      modelling_choice: no longitudinal effect of a rudder in the linear model.
    CD: *zero_CD
    CY: &rud_CY
      value: 0.001455
      unit: 1/deg
      source: mcair
      modelling_choice: McAir CY_dr 0.00291 /deg (both rudders) split evenly.
    Cl: &rud_Cl
      value: 0.0000445
      unit: 1/deg
      source: mcair
      modelling_choice: McAir Cl_dr 0.000089 /deg (both rudders) split evenly.
    Cm: &zero_Cm
      value: 0.0
      unit: 1/rad
      source: choice
      modelling_choice: no longitudinal effect of a rudder in the linear model.
    Cn: &rud_Cn
      value: -0.00064
      unit: 1/deg
      source: mcair
      modelling_choice: McAir Cn_dr -0.00128 /deg (both rudders) split evenly.
  rudder_right:
    CL: *zero_CL
    CD: *zero_CD
    CY: *rud_CY
    Cl: *rud_Cl
    Cm: *zero_Cm
    Cn: *rud_Cn
  canard_left:
    CL: &can_CL
      value: 0.05
      unit: 1/rad
      source: choice
      modelling_choice: canard derivatives not in public reach (DESIGN.md); small lift of one canard.
    CD: *zero_CD
    CY:
      value: 0.02
      unit: 1/rad
      source: choice
      modelling_choice: canard dihedral tilts the left canard's lift to the right.
    Cl:
      value: 0.005
      unit: 1/rad
      source: choice
      modelling_choice: small rolling moment of one canard (short arm).
    Cm: &can_Cm
      value: 0.06
      unit: 1/rad
      source: choice
      modelling_choice: canard ahead of the CG, nose-up for TED; magnitude a modelling choice.
    Cn:
      value: 0.015
      unit: 1/rad
      source: choice
      modelling_choice: limited differential-canard yaw control (paper, Sec. V); side force ahead of CG.
  canard_right:
    CL: *can_CL
    CD: *zero_CD
    CY:
      value: -0.02
      unit: 1/rad
      source: choice
      modelling_choice: mirror of canard_left.
    Cl:
      value: -0.005
      unit: 1/rad
      source: choice
      modelling_choice: mirror of canard_left.
    Cm: *can_Cm
    Cn:
      value: -0.015
      unit: 1/rad
      source: choice
      modelling_choice: mirror of canard_left.
