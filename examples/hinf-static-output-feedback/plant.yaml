# The standard plant of a small static-output-feedback H-infinity problem:
#   x' = -x + w + u,  z = [x; r u] with r = 0.5,  y = x.
# With u = K y the closed loop has ||T_wz||_inf = sqrt(1 + r^2 K^2)/(1 - K)
# (K < 1), smallest at K* = -1/r^2 = -4 with ||T_wz||_inf = r/sqrt(1 + r^2)
# = 0.4472 (-6.99 dB).
format: aerotune-model/1
name: hinf-sof-plant
metadata:
  description: "Standard plant P (inputs w, u; outputs z, y) of a first-order SOF H-infinity problem. Continuous time."
sample_time: 0  # continuous
states:
  - {name: x, unit: ""}
inputs:
  - {name: w1, unit: "", description: "disturbance"}
  - {name: u1, unit: "", description: "control"}
outputs:
  - {name: z1, unit: "", description: "performance: the state"}
  - {name: z2, unit: "", description: "performance: r u"}
  - {name: y1, unit: "", description: "measurement"}
A:
  - [-1.0]
B:
  - [1.0, 1.0]
C:
  - [1.0]
  - [0.0]
  - [1.0]
D:
  - [0.0, 0.0]
  - [0.0, 0.5]
  - [0.0, 0.0]
