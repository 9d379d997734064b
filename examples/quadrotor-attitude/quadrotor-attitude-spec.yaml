# A second vehicle: a quadrotor's roll and pitch attitude loops at 250 Hz in
# the explicit architecture form (no template): per axis an angle P feeding
# a two-degree-of-freedom rate PID with a derivative filter and the
# derivative on the (filtered) measurement, back-calculation anti-windup on
# the normalised actuator range. The model's values are illustrative (see
# quadrotor-attitude.yaml).
aerotune: 1
name: quadrotor-attitude
description: >
  Quadrotor roll/pitch attitude, 250 Hz: angle P -> rate PID (Tf, derivative
  on measurement), motor lag in the model, actuators normalised to [-1, 1].

models:
  - {name: hover, file: quadrotor-attitude.yaml}

architecture:
  sample_time: 0.004              # s (250 Hz)
  plant_discretization: zoh
  inputs: [roll.cmd, pitch.cmd]
  plant:
    inputs: [u_roll, u_pitch]
    outputs: [phi, theta, p, q]
  analysis_points: [u_roll, u_pitch]
  blocks:
    # roll: angle P feeding a rate PID (derivative on the filtered gyro rate)
    - name: roll.error
      type: sum
      axis: roll
      inputs: [+roll.cmd, -phi]
      outputs: {out: roll.e_angle}
    - name: roll.angle
      type: gain
      axis: roll
      inputs: {in: roll.e_angle}
      outputs: {out: roll.rate_ref}
      parameters:
        k: {start: 5, lower: 0.5, upper: 20}      # angle P (1/s)
    - name: roll.gyro_filter                               # parameters roll.gyro_filter.fc, .zeta
      type: low_pass
      options: {order: 2}
      inputs: {in: p}
      outputs: {out: roll.rate_f}
      parameters:
        fc: 80                                            # Hz, fixed
        zeta: 0.7071
    - name: roll.rate
      type: pid
      axis: roll
      options: {form: two_dof, derivative_on: measurement, derivative_filter: Tf}
      inputs: {r: roll.rate_ref, y: roll.rate_f, aw: roll.aw}
      outputs: {u: roll.u_pid}
      parameters:
        kP: {start: 0.05, lower: 0, upper: 1}
        kI: {start: 0.05, lower: 0, upper: 2}
        kD: {start: 0.001, lower: 0, upper: 0.02}
        kaw: 20                                           # 1/s, back-calculation
        Tf: 0.004                                         # s, the D-term filter (40 Hz)
    - name: roll.saturation
      type: saturation
      axis: roll
      inputs: {in: roll.u_pid}
      outputs: {out: u_roll, excess: roll.aw}
      parameters: {lower: -1, upper: 1}
    - name: roll.reference_model
      type: command_filter
      axis: roll
      inputs: {cmd: roll.cmd}
      outputs: {ref: roll.ref}
      parameters: {wn: 2.5, zeta: 1}                     # the response asked for (Hz)
    # pitch: angle P feeding a rate PID (derivative on the filtered gyro rate)
    - name: pitch.error
      type: sum
      axis: pitch
      inputs: [+pitch.cmd, -theta]
      outputs: {out: pitch.e_angle}
    - name: pitch.angle
      type: gain
      axis: pitch
      inputs: {in: pitch.e_angle}
      outputs: {out: pitch.rate_ref}
      parameters:
        k: {start: 5, lower: 0.5, upper: 20}      # angle P (1/s)
    - name: pitch.gyro_filter                               # parameters pitch.gyro_filter.fc, .zeta
      type: low_pass
      options: {order: 2}
      inputs: {in: q}
      outputs: {out: pitch.rate_f}
      parameters:
        fc: 80                                            # Hz, fixed
        zeta: 0.7071
    - name: pitch.rate
      type: pid
      axis: pitch
      options: {form: two_dof, derivative_on: measurement, derivative_filter: Tf}
      inputs: {r: pitch.rate_ref, y: pitch.rate_f, aw: pitch.aw}
      outputs: {u: pitch.u_pid}
      parameters:
        kP: {start: 0.05, lower: 0, upper: 1}
        kI: {start: 0.05, lower: 0, upper: 2}
        kD: {start: 0.001, lower: 0, upper: 0.02}
        kaw: 20                                           # 1/s, back-calculation
        Tf: 0.004                                         # s, the D-term filter (40 Hz)
    - name: pitch.saturation
      type: saturation
      axis: pitch
      inputs: {in: pitch.u_pid}
      outputs: {out: u_pitch, excess: pitch.aw}
      parameters: {lower: -1, upper: 1}
    - name: pitch.reference_model
      type: command_filter
      axis: pitch
      inputs: {cmd: pitch.cmd}
      outputs: {ref: pitch.ref}
      parameters: {wn: 2.5, zeta: 1}                     # the response asked for (Hz)
  axes:
    - {name: roll, command: roll.cmd, controlled: phi, reference: roll.ref, actuator: u_roll, command_filter: roll.reference_model}
    - {name: pitch, command: pitch.cmd, controlled: theta, reference: pitch.ref, actuator: u_pitch, command_filter: pitch.reference_model}

frequency_grid: {from_hz: 0.05, to_hz: nyquist, points: 300}

goals:
  - kind: margins                 # disk margins for 6 dB / 45 deg at each actuator
    points: [u_roll, u_pitch]
    gain_margin_db: 6
    phase_margin_deg: 45
  - kind: overshoot               # <= 10 % on a step in angle
    axes: [roll, pitch]
    max_percent: 10
    horizon_s: 2
  - kind: actuator_use            # a 30 deg step asks for at most 80 % of the range
    axes: [roll, pitch]
    step_size: 0.5236             # rad (30 deg)
    actuator_range: [-1, 1]
    fraction: 0.8
    horizon_s: 1
  - kind: stability               # every pole decays at >= 1 1/s: the rate integrators
    min_decay: 1                  # act within a second (trim, disturbances)
  - kind: step_tracking           # soft: follow the 2.5 Hz reference model
    axes: [roll, pitch]
    horizon_s: 1.5

tuning:
  backend: nlopt
  algorithm: slsqp
  starts: 4
  seed: 1
