# One 5 cm step up, then standing on the tread: dcm-plan simulate walks it, iCub does not (see
# docs/robot.md).
com_height: 0.55
sampling_time: 0.1
support_margin: 0.01
foot:
  corners: [[0.08, 0.036], [-0.08, 0.036], [-0.08, -0.036], [0.08, -0.036]]
weights:
  dcm_tracking: [1.0, 1.0, 100.0]
contacts:
  left:
    - {position: [0, 0.075, 0], activation: 0, deactivation: 2.4}
    - {position: [0.25, 0.075, 0.05], activation: 3.2, deactivation: 4.4}
  right:
    - {position: [0, -0.075, 0], activation: 0, deactivation: 1.0}
    - {position: [0.25, -0.075, 0.05], activation: 1.8, deactivation: 4.4}
