com_height: 0.53
sampling_time: 0.1
gravity: 9.81
integrator: euler
foot:
  corners: [[0.1, 0.04], [-0.1, 0.04], [-0.1, -0.04], [0.1, -0.04]]
contacts:
  left:
    - {position: [0, 0.07, 0], yaw: 0, activation: 0, deactivation: 2}
  right:
    - {position: [0, -0.07, 0], yaw: 0, activation: 0, deactivation: 2}
initial_state:
  dcm: [0.12, 0, 0.53]
  dcm_velocity: [0.3, 0, 0]
