com_height: 0.53
sampling_time: 0.1
gravity: 9.81
integrator: euler
foot:
  corners: [[0.1, 0.04], [-0.1, 0.04], [-0.1, -0.04], [0.1, -0.04]]
contacts:
  left:
    - {position: [0, 0.07, 0], yaw: 0, activation: 0, deactivation: 1.6}
    - {position: [0, -0.03, 0], yaw: 0, activation: 2.2, deactivation: 3.1}
  right:
    - {position: [0, -0.07, 0], yaw: 0, activation: 0, deactivation: 0.7}
    - {position: [0, -0.17, 0], yaw: 0, activation: 1.3, deactivation: 3.1}
