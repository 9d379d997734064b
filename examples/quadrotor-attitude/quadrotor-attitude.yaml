# Quadrotor roll and pitch attitude about hover, with first-order motor lag.
# ILLUSTRATIVE VALUES, not identified: a 1.2 kg, 450 mm X-frame quadrotor.
#   Ixx = 0.0125 kg m^2, Iyy = 0.0140 kg m^2 (roll and pitch inertia)
#   arm l = 0.225 m; a normalised command u in [-1, 1] moves each motor's
#   thrust by +-2 N (half the headroom above a 3 N hover thrust), so full
#   roll command is L = 4 * 2 N * l sin(45 deg) = 1.273 N m:
#     p' = 1.273 / 0.0125 * m_r = 101.8 m_r  rad/s^2
#     q' = 1.273 / 0.0140 * m_p =  90.9 m_p  rad/s^2
#   motor (ESC + rotor) lag tau_m = 0.025 s: m' = (u - m) / tau_m = 40 (u - m)
#   small rotor damping of the body rates: -0.4 1/s
# Replace with identified values (a step or chirp on each axis) before
# flying gains tuned on it.
format: aerotune-model/1
name: quadrotor-attitude
metadata:
  vehicle: "illustrative 1.2 kg 450 mm X-frame quadrotor"
  condition: hover
  source: "illustrative values (see the comments at the top of this file); not an identified model"
  description: "Roll and pitch rigid-body attitude dynamics about hover with first-order motor lag. Continuous time."
  extra:
    units: "rad, rad/s, s; inputs are normalised moment commands in [-1, 1]"
sample_time: 0  # continuous
states:
  - {name: phi, unit: "rad", description: "roll angle"}
  - {name: p, unit: "rad/s", description: "roll rate"}
  - {name: m_r, unit: "1", description: "roll moment command after the motor lag"}
  - {name: theta, unit: "rad", description: "pitch angle"}
  - {name: q, unit: "rad/s", description: "pitch rate"}
  - {name: m_p, unit: "1", description: "pitch moment command after the motor lag"}
inputs:
  - {name: u_roll, unit: "1", description: "normalised roll moment command, range [-1, 1]"}
  - {name: u_pitch, unit: "1", description: "normalised pitch moment command, range [-1, 1]"}
outputs:
  - {name: phi, unit: "rad", description: "roll angle"}
  - {name: theta, unit: "rad", description: "pitch angle"}
  - {name: p, unit: "rad/s", description: "roll rate (gyro)"}
  - {name: q, unit: "rad/s", description: "pitch rate (gyro)"}
A:  # rows: x'; columns: phi p m_r theta q m_p
  - [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]      # phi'
  - [0.0, -0.4, 101.8, 0.0, 0.0, 0.0]   # p'
  - [0.0, 0.0, -40.0, 0.0, 0.0, 0.0]    # m_r'
  - [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]      # theta'
  - [0.0, 0.0, 0.0, 0.0, -0.4, 90.9]    # q'
  - [0.0, 0.0, 0.0, 0.0, 0.0, -40.0]    # m_p'
B:  # rows: x'; columns: u_roll u_pitch
  - [0.0, 0.0]
  - [0.0, 0.0]
  - [40.0, 0.0]
  - [0.0, 0.0]
  - [0.0, 0.0]
  - [0.0, 40.0]
C:  # rows: outputs; columns: phi p m_r theta q m_p
  - [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # phi
  - [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]  # theta
  - [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]  # p
  - [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]  # q
D:
  - [0.0, 0.0]
  - [0.0, 0.0]
  - [0.0, 0.0]
  - [0.0, 0.0]
