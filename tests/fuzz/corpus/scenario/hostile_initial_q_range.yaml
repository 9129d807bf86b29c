robot: planar_2link
clock: lockstep
duration: 1.0
initial_q: [0.1, 4.0]
