# Koditschek (1987), sec. 4.2.1, Theorem 3 (eq. 20): tau = k(q) - K1 (q - q_d) - K2 q' brings any
# arm to rest at q_d from anywhere, with V = 1/2 e^T K1 e + 1/2 q'^T M q' never rising (V' =
# -q'^T K2 q'). On the PUMA 560 (Armstrong, Khatib and Burdick 1986 parameters), from the zero
# posture to a set point that moves every joint. Plant: the rigid arm of eq. 15 (no motors, no
# friction), torque limits on.
name: pd_gravity_puma
description: "PUMA 560, PD + gravity cancellation (Theorem 3) to a set point; V non-increasing"
cites: "Koditschek (1987), sec. 4.2.1, Theorem 3, eq. 20"
robot: puma560
clock: lockstep
duration: 4.0
initial_q: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
plant:
  motors: false
  friction: false
controller:
  law: pd_gravity
  gains:
    # K1 [N m/rad], K2 [N m s/rad], diagonal: about M_ii w^2 and 2 M_ii w for w = 7..10 rad/s and
    # zeta ~ 1 (M_ii at the set point: 2.9, 1.8, 0.36, 1.7e-3, 6.4e-4, 4e-5 kg m^2); the wrist's
    # tiny inertias need tiny gains, or the 1 ms sampled damping kd dt / M_ii exceeds 2.
    kp: [150, 200, 40, 0.2, 0.1, 0.005]
    kd: [40, 40, 8, 0.04, 0.015, 0.001]
  set_point: [0.5, -0.5, 0.4, 0.3, -0.4, 0.3]
expect:
  final_error_below: 1.0e-3            # [rad]
  lyapunov_non_increasing: {from: 0.0, tolerance: 1.0e-3}
  certified: {from: 0.002}   # the first state carries the plant's start-up fallback flag
  max_refusals: 0
  swaps: []
  certificate: {violations_max: 0}
