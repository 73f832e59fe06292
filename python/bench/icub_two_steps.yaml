# iCub's two steps (the robot suite's short walk): pushed forward at mid single support by
# python/bench/robot_push.py.
com_height: 0.53
sampling_time: 0.1
foot:
  corners: [[0.08, 0.036], [-0.08, 0.036], [-0.08, -0.036], [0.08, -0.036]]
contacts:
  left:
    - {position: [0, 0.075, 0], activation: 0, deactivation: 2.2}
    - {position: [0.1, 0.075, 0], activation: 2.9, deactivation: 3.9}
  right:
    - {position: [0, -0.075, 0], activation: 0, deactivation: 1.0}
    - {position: [0.1, -0.075, 0], activation: 1.7, deactivation: 3.9}
