# The reference tuning problem (specs/r50-inner-loop.yaml) with its model
# set replaced by the uncertainty of the rotor: one gain set that meets
# every hard goal wherever Lb, Ma and tau_f lie within +-20 % of their
# identified values (worst-case tuning, README "Uncertain models").
aerotune: 1
name: r50-inner-loop-worst-case
description: >
  R-50 hover inner loop: per axis a command filter, PID (PI for heave) with
  back-calculation anti-windup, feedforward c(z-a)/(z-b) and, on roll and
  pitch, a pole-cancellation notch; 23 tunable gains.

models:
  # The nominal model with the rotor's uncertainty (Lb, Ma, tau_f +-20 %,
  # models/r50-hover.yaml): tune searches that box for the worst point and
  # tunes on it too, instead of the two hand-picked vertices.
  - {name: nominal, file: ../models/r50-hover.yaml, uncertainty: worst-case}

architecture:
  template: cascaded-inner-loop
  sample_time: 0.01              # s (100 Hz)
  plant_discretization: zoh
  computation_delay_samples: 0
  actuator_range: [-1, 1]        # normalised stick, every input
  antiwindup_gain: 10            # 1/s, back-calculation (fixed)
  axes:
    roll:
      actuator: dlat
      sign: +1
      angle: phi
      rate: p
      wn_hz: 1.3
      zeta: 1
      notch: {wz: 11.880, zz: 0.2241, wp: 30, zp: 1}   # rad/s; double real pole at -30 rad/s
      gains:
        kP: {start: 0.3, lower: 0, upper: 10}
        kI: {start: 0.2, lower: 0, upper: 10}
        kD: {start: 0.06, lower: 0, upper: 5}
        a: {start: 0, lower: -0.99, upper: 0.99}
        b: {start: 0, lower: -0.99, upper: 0.99}
        c: {start: 0, lower: -10, upper: 10}
    pitch:
      actuator: dlon
      sign: -1                   # positive dlon pitches the nose down
      angle: theta
      rate: q
      wn_hz: 1.3
      zeta: 1
      notch: {wz: 8.366, zz: 0.2032, wp: 30, zp: 1}
      gains:
        kP: {start: 0.5, lower: 0, upper: 10}
        kI: {start: 0.3, lower: 0, upper: 10}
        kD: {start: 0.1, lower: 0, upper: 5}
        a: {start: 0, lower: -0.99, upper: 0.99}
        b: {start: 0, lower: -0.99, upper: 0.99}
        c: {start: 0, lower: -10, upper: 10}
    yaw:
      actuator: dped
      sign: +1
      angle: psi
      rate: r
      wn_hz: 1.5
      zeta: 1
      gains:
        kP: {start: 0.6, lower: 0, upper: 10}
        kI: {start: 0.2, lower: 0, upper: 10}
        kD: {start: 0.1, lower: 0, upper: 5}
        a: {start: 0, lower: -0.99, upper: 0.99}
        b: {start: 0, lower: -0.99, upper: 0.99}
        c: {start: 0, lower: -10, upper: 10}
    heave:
      actuator: dcol
      sign: +1
      rate: hdot                 # climb rate (ft/s); PI on hdot_ref - hdot
      wn_hz: 0.8
      zeta: 1
      gains:
        kP: {start: 0.05, lower: 0, upper: 10}
        kI: {start: 0.02, lower: 0, upper: 10}
        a: {start: 0, lower: -0.99, upper: 0.99}
        b: {start: 0, lower: -0.99, upper: 0.99}
        c: {start: 0, lower: -10, upper: 10}

frequency_grid: {from_hz: 0.01, to_hz: nyquist, points: 400}

# The reference goals ("The reference spec, exactly"): hard on every model,
# at each axis's plant input, loop at a time with every other loop closed.
goals:
  - kind: margins                 # disk margin for GM 6 dB / PM 45 deg: alpha = 0.8284
    name: disk-margins
    points: [dlat, dlon, dped, dcol]
    gain_margin_db: 6
    phase_margin_deg: 45
  - kind: sensitivity             # |S| <= 5 dB everywhere, <= -21.2 dB at and below 0.05 Hz
    name: sensitivity
    points: [dlat, dlon, dped, dcol]
    peak_db: 5
    low_db: -21.2
    low_frequency_hz: 0.05
  - kind: gain                    # max |FF| <= 29.5 dB, each axis's feedforward filter
    name: feedforward-gain
    axes: [roll, pitch, yaw, heave]
    bound_db: 29.5
  - kind: feedforward_authority   # |u_ff| <= 0.3 of the half-range for a 1-unit command step
    name: feedforward-authority
    axes: [roll, pitch, yaw, heave]
    step_size: 1
    fraction: 0.3
  - kind: stability               # every closed-loop pole decays at >= 0.01 1/s
    min_decay: 0.01
  - kind: step_tracking           # soft: gap to the command filter's own output, 3 s
    name: step-tracking
    axes: [roll, pitch, yaw, heave]
    horizon_s: 3

tuning:
  backend: nlopt
  algorithm: slsqp
  starts: 8
  seed: 1
