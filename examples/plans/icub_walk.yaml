# iCub (iCubGazeboV2_5) walks six steps on the flat: its sole (0.16 x 0.072 m), its CoM height
# with bent knees, steps of 0.1 m, 0.7 s single and 0.5 s double support (see docs/robot.md).
com_height: 0.53
sampling_time: 0.1
gravity: 9.81
integrator: euler
foot:
  corners: [[0.08, 0.036], [-0.08, 0.036], [-0.08, -0.036], [0.08, -0.036]]
contacts:
  left:
    - {position: [0, 0.075, 0], yaw: 0, activation: 0, deactivation: 2.2}
    - {position: [0.2, 0.075, 0], yaw: 0, activation: 2.9, deactivation: 4.6}
    - {position: [0.4, 0.075, 0], yaw: 0, activation: 5.3, deactivation: 7}
    - {position: [0.5, 0.075, 0], yaw: 0, activation: 7.7, deactivation: 8.9}
  right:
    - {position: [0, -0.075, 0], yaw: 0, activation: 0, deactivation: 1}
    - {position: [0.1, -0.075, 0], yaw: 0, activation: 1.7, deactivation: 3.4}
    - {position: [0.3, -0.075, 0], yaw: 0, activation: 4.1, deactivation: 5.8}
    - {position: [0.5, -0.075, 0], yaw: 0, activation: 6.5, deactivation: 8.9}
