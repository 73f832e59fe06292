com_height: 0.53
sampling_time: 0.1
gravity: 9.81
integrator: euler
foot:
  corners: [[0.1, 0.04], [-0.1, 0.04], [-0.1, -0.04], [0.1, -0.04]]
contacts:
  left:
    - {position: [0, 0.07, 0], yaw: 0, activation: 0, deactivation: 1.6}
    - {position: [0.200876025, 0.13504479, 0], yaw: 0.4, activation: 2.2, deactivation: 3.4}
    - {position: [0.360565461, 0.273179818, 0], yaw: 0.8, activation: 4, deactivation: 4.9}
  right:
    - {position: [0, -0.07, 0], yaw: 0, activation: 0, deactivation: 0.7}
    - {position: [0.131514842, -0.044764341, 0], yaw: 0.2, activation: 1.3, deactivation: 2.5}
    - {position: [0.366700556, 0.080554125, 0], yaw: 0.6, activation: 3.1, deactivation: 4.9}
