com_height: 0.53
sampling_time: 0.05
gravity: 9.81
integrator: euler
foot:
  corners: [[0.1, 0.04], [-0.1, 0.04], [-0.1, -0.04], [0.1, -0.04]]
contacts:
  left:
    - {position: [0, 0.07, 0], yaw: 0, activation: 0, deactivation: 1.6}
    - {position: [0.3, 0.07, 0], yaw: 0, activation: 2.2, deactivation: 3.4}
    - {position: [0.6, 0.07, 0], yaw: 0, activation: 4, deactivation: 5.2}
    - {position: [0.9, 0.07, 0], yaw: 0, activation: 5.8, deactivation: 7}
    - {position: [1.2, 0.07, 0], yaw: 0, activation: 7.6, deactivation: 8.8}
    - {position: [1.5, 0.07, 0], yaw: 0, activation: 9.4, deactivation: 10.6}
    - {position: [1.8, 0.07, 0], yaw: 0, activation: 11.2, deactivation: 12.4}
    - {position: [2.1, 0.07, 0], yaw: 0, activation: 13, deactivation: 14.2}
    - {position: [2.4, 0.07, 0], yaw: 0, activation: 14.8, deactivation: 16}
    - {position: [2.7, 0.07, 0], yaw: 0, activation: 16.6, deactivation: 17.8}
    - {position: [3, 0.07, 0], yaw: 0, activation: 18.4, deactivation: 19.6}
    - {position: [3.3, 0.07, 0], yaw: 0, activation: 20.2, deactivation: 21.4}
    - {position: [3.6, 0.07, 0], yaw: 0, activation: 22, deactivation: 23.2}
    - {position: [3.9, 0.07, 0], yaw: 0, activation: 23.8, deactivation: 25}
    - {position: [4.2, 0.07, 0], yaw: 0, activation: 25.6, deactivation: 26.8}
    - {position: [4.5, 0.07, 0], yaw: 0, activation: 27.4, deactivation: 28.3}
  right:
    - {position: [0, -0.07, 0], yaw: 0, activation: 0, deactivation: 0.7}
    - {position: [0.15, -0.07, 0], yaw: 0, activation: 1.3, deactivation: 2.5}
    - {position: [0.45, -0.07, 0], yaw: 0, activation: 3.1, deactivation: 4.3}
    - {position: [0.75, -0.07, 0], yaw: 0, activation: 4.9, deactivation: 6.1}
    - {position: [1.05, -0.07, 0], yaw: 0, activation: 6.7, deactivation: 7.9}
    - {position: [1.35, -0.07, 0], yaw: 0, activation: 8.5, deactivation: 9.7}
    - {position: [1.65, -0.07, 0], yaw: 0, activation: 10.3, deactivation: 11.5}
    - {position: [1.95, -0.07, 0], yaw: 0, activation: 12.1, deactivation: 13.3}
    - {position: [2.25, -0.07, 0], yaw: 0, activation: 13.9, deactivation: 15.1}
    - {position: [2.55, -0.07, 0], yaw: 0, activation: 15.7, deactivation: 16.9}
    - {position: [2.85, -0.07, 0], yaw: 0, activation: 17.5, deactivation: 18.7}
    - {position: [3.15, -0.07, 0], yaw: 0, activation: 19.3, deactivation: 20.5}
    - {position: [3.45, -0.07, 0], yaw: 0, activation: 21.1, deactivation: 22.3}
    - {position: [3.75, -0.07, 0], yaw: 0, activation: 22.9, deactivation: 24.1}
    - {position: [4.05, -0.07, 0], yaw: 0, activation: 24.7, deactivation: 25.9}
    - {position: [4.35, -0.07, 0], yaw: 0, activation: 26.5, deactivation: 28.3}
