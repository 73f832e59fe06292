# A quadruped trot: diagonal pairs swing in turn, all four feet down between swings; every
# foot has its own sole (the outer edge wider), and the eCMP keeps 1 cm from every edge.
com_height: 0.45
sampling_time: 0.1
support_margin: 0.01
soles:
  front_left: {corners: [[0.04, 0.04], [-0.04, 0.04], [-0.04, -0.02], [0.04, -0.02]]}
  hind_left: {corners: [[0.04, 0.04], [-0.04, 0.04], [-0.04, -0.02], [0.04, -0.02]]}
  front_right: {corners: [[0.04, 0.02], [-0.04, 0.02], [-0.04, -0.04], [0.04, -0.04]]}
  hind_right: {corners: [[0.04, 0.02], [-0.04, 0.02], [-0.04, -0.04], [0.04, -0.04]]}
contacts:
  front_left:
    - {position: [0.25, 0.15, 0.0], activation: 0.0, deactivation: 0.4}
    - {position: [0.35, 0.15, 0.0], activation: 0.7, deactivation: 1.4}
    - {position: [0.45, 0.15, 0.0], activation: 1.7, deactivation: 2.8}
  hind_right:
    - {position: [-0.25, -0.15, 0.0], activation: 0.0, deactivation: 0.4}
    - {position: [-0.15, -0.15, 0.0], activation: 0.7, deactivation: 1.4}
    - {position: [-0.05, -0.15, 0.0], activation: 1.7, deactivation: 2.8}
  front_right:
    - {position: [0.25, -0.15, 0.0], activation: 0.0, deactivation: 0.9}
    - {position: [0.35, -0.15, 0.0], activation: 1.2, deactivation: 1.9}
    - {position: [0.45, -0.15, 0.0], activation: 2.2, deactivation: 2.8}
  hind_left:
    - {position: [-0.25, 0.15, 0.0], activation: 0.0, deactivation: 0.9}
    - {position: [-0.15, 0.15, 0.0], activation: 1.2, deactivation: 1.9}
    - {position: [-0.05, 0.15, 0.0], activation: 2.2, deactivation: 2.8}
