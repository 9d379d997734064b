# Static-output-feedback H-infinity: minimise ||T_wz||_inf over u = K y.
# The plant is discretised by Tustin, which keeps its continuous norms (the
# bilinear map commutes with closing the loop), so the tuned norm is the
# continuous optimum r/sqrt(1 + r^2) = 0.4472 at K = -4. Tustin gives the
# plant direct feedthrough u -> y: u = K y is an algebraic loop, solved
# exactly with the plant.
aerotune: 1
name: hinf-static-output-feedback
models:
  - {name: plant, file: plant.yaml}
architecture:
  sample_time: 0.01
  plant_discretization: tustin
  inputs: [w1]
  plant:
    inputs: [w1, u1]
    outputs: [z1, z2, y1]
  analysis_points: [u1]
  blocks:
    - name: K
      type: matrix_gain
      inputs: {in: [y1]}
      outputs: {out: [u1]}
      parameters:
        K1_1: {start: -0.5, lower: -20, upper: 0.9}
goals:
  - kind: gain                 # ||T_wz||_inf, minimised
    hard: false
    inputs: [w1]
    outputs: [z1, z2]
    bound_db: 0
  - kind: stability
tuning:
  starts: 2
  seed: 1
  soft_tolerance: 0
