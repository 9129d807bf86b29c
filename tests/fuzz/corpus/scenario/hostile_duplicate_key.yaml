robot: planar_2link
clock: lockstep
duration: 1.0
controller:
  law: pd_gravity
  law: computed_torque
