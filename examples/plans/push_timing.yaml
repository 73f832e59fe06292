com_height: 0.53
sampling_time: 0.1
gravity: 9.81
integrator: euler
foot:
  corners: [[0.1, 0.04], [-0.1, 0.04], [-0.1, -0.04], [0.1, -0.04]]
# Replans with step adjustment (`dcm-plan simulate --step-adjustment`) may move every contact
# not yet on the ground within the default box (x ±0.15 m, y ±0.08 m in its foot frame) and,
# with `timing`, land it up to 0.2 s sooner or 0.1 s later, at the price
# timing_weight·(|τ| + τ²) (default timing_weight 1); the events after a moved landing move
# with it. Pushed forward at mid single support (2.8 s), the 0.1 s walk recovers 1.1 m/s:
#   dcm-plan simulate examples/plans/push_timing.yaml --push 2.8:1.1,0,0 --step-adjustment --replan-horizon 2 --plot pushed.svg
step_adjustment: {timing: [-0.2, 0.1]}
contacts:
  left:
    - {position: [0, 0.07, 0], yaw: 0, activation: 0, deactivation: 1.6}
    - {position: [0.3, 0.07, 0], yaw: 0, activation: 2.2, deactivation: 3.4}
    - {position: [0.6, 0.07, 0], yaw: 0, activation: 4, deactivation: 5.2}
    # The last step: a contact's own box overrides the plan's ([0, 0] pins an axis).
    - {position: [0.9, 0.07, 0], yaw: 0, activation: 5.8, deactivation: 6.7, adjust: {x: [-0.05, 0.05], y: [0, 0]}}
  right:
    - {position: [0, -0.07, 0], yaw: 0, activation: 0, deactivation: 0.7}
    - {position: [0.15, -0.07, 0], yaw: 0, activation: 1.3, deactivation: 2.5}
    - {position: [0.45, -0.07, 0], yaw: 0, activation: 3.1, deactivation: 4.3}
    - {position: [0.75, -0.07, 0], yaw: 0, activation: 4.9, deactivation: 6.7}
