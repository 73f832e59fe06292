# The paper's three steps of 5 cm for iCub (iCubGazeboV2_5), one tread at a time (each foot in turn
# onto the next tread, 0.2 m deep): iCub's sole (0.16 x 0.072 m), its CoM height with bent knees,
# and a swing foot that rises 5 cm above the higher contact at 40 % of the swing, so that its toe
# clears the riser. The simulated iCub climbs it (docs/robot.md: deeper treads overload its knee).
com_height: 0.55
sampling_time: 0.1
gravity: 9.81
integrator: euler
support_margin: 0.01
foot:
  corners: [[0.08, 0.036], [-0.08, 0.036], [-0.08, -0.036], [0.08, -0.036]]
weights:
  dcm_tracking: [1.0, 1.0, 100.0]
swing: {height: 0.05, apex: 0.4, landing_velocity: 0.0}
contacts:
  left:
    - {position: [0, 0.075, 0], yaw: 0, activation: 0, deactivation: 2.4}
    - {position: [0.2, 0.075, 0.05], yaw: 0, activation: 3.2, deactivation: 5.2}
    - {position: [0.4, 0.075, 0.1], yaw: 0, activation: 6, deactivation: 8}
    - {position: [0.6, 0.075, 0.15], yaw: 0, activation: 8.8, deactivation: 10}
  right:
    - {position: [0, -0.075, 0], yaw: 0, activation: 0, deactivation: 1}
    - {position: [0.2, -0.075, 0.05], yaw: 0, activation: 1.8, deactivation: 3.8}
    - {position: [0.4, -0.075, 0.1], yaw: 0, activation: 4.6, deactivation: 6.6}
    - {position: [0.6, -0.075, 0.15], yaw: 0, activation: 7.4, deactivation: 10}
