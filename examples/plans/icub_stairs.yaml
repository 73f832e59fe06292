# iCub (iCubGazeboV2_5) climbs the paper's three steps of 5 cm, then brings its left foot beside
# the right on the top tread: iCub's sole (0.16 x 0.072 m), its CoM height with bent knees (see docs/robot.md).
com_height: 0.53
sampling_time: 0.1
gravity: 9.81
integrator: euler
foot:
  corners: [[0.08, 0.036], [-0.08, 0.036], [-0.08, -0.036], [0.08, -0.036]]
contacts:
  left:
    - {position: [0, 0.075, 0], yaw: 0, activation: 0, deactivation: 2.4}
    - {position: [0.36, 0.075, 0.1], yaw: 0, activation: 3.2, deactivation: 5.2}
    - {position: [0.54, 0.075, 0.15], yaw: 0, activation: 6, deactivation: 7.2}
  right:
    - {position: [0, -0.075, 0], yaw: 0, activation: 0, deactivation: 1}
    - {position: [0.18, -0.075, 0.05], yaw: 0, activation: 1.8, deactivation: 3.8}
    - {position: [0.54, -0.075, 0.15], yaw: 0, activation: 4.6, deactivation: 7.2}
