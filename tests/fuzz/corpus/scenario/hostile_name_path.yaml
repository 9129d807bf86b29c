robot: planar_2link
clock: lockstep
duration: 1.0
name: "../../../../elsewhere/x"
