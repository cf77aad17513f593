# The default profile: the same guarantee (every step of q_v is checked by the
# prediction; delta_p = delta_u = 0.1 and the obstacle margin delta are the paper's),
# with the margin used aggressively. Measured and argued in docs/speed.md.
description: fast governed missions (default)
robots:
  husky_a200:
    governor:
      # Cruise speed kappa_u (1 - delta_u) v_max / (1 + kappa_u): 0.45 m/s with the
      # paper's kappa_u = 1, 0.87 m/s with 30 (the tightened limit is 0.9 m/s).
      kappa_u: 30.0
      # Near obstacles the step is kappa_o x the clearance margin left (m/s per m):
      # with 1 the reference crawls wherever the predicted motion is within 0.9 m.
      kappa_o: 40.0
      kappa_p: 10.0
      # T = 2 s is 3 time constants of rho at k1 = 1.5 (the terminal check covers
      # the rest); 40 steps instead of 80 per prediction.
      horizon: 2.0
      # 2 tau^2 k1 2 v_lim = 2 (0.1)^2 1.5 (2 x 0.9) = 5.4 cm for the realistic base
      # (safety_margin.py); k1 2 v_lim = 2.7 m/s^2 stays below accel_max = 3.
      model_margin: 0.055
      # theta_v turns at most 1.2 rad per m of margin (~1 rad/s at cruise, paper 2):
      # leaves room in the omega margin for the lagged base's heading error.
      max_heading_rate: 1.2
      # The prediction's base follows the command through the Husky's 0.1 s
      # velocity lag (and its acceleration limits), from the governor's estimate of
      # its velocity: the realistic plant then turns as predicted.
      velocity_lag: 0.1
      # The polar law's omega is steep near the set-point (~(k2 + k1 k3) / rho per m
      # of estimate error) and the fast profile uses the whole omega margin: the
      # sparse noisy estimate jumps by 2-3 cm. Predicted limit 1.4 rad/s; measured
      # peaks <= 1.52 rad/s with k3 = 1 (docs/speed.md). Turning in place (the
      # terminal law, independent of the position) is checked against 1.8 rad/s.
      omega_model_margin: 0.4
      # The planner keeps 0.3 m more where it can: the robot lags 0.58 m behind
      # q_v at cruise and cuts its corners.
      cruise_margin: 0.3
      # q_v may move at twice the tightened speed limit while it leads the robot by
      # less than the cruise lead v_limit / k1 = 0.6 m (4.5 cm per step at most): the
      # robot accelerates behind a lead that builds sooner (docs/speed.md).
      lead_speed_factor: 2.0
    stabilizer:
      # The robot lags rho = s / k1 behind q_v: 1.1 m at 0.87 m/s with the paper's
      # k1 = 0.8, 0.58 m with 1.5 (less corner cutting, a quicker arrival).
      k1: 1.5
      # k3 weights the final heading (beta): with k1 k3 = 4.5 (paper k3 = 3) omega
      # jumped by ~0.8 rad/s when the estimate jumped at 0.2 m from a q_v facing
      # 0.8 rad away (2.06-2.18 rad/s > omega_max on the lagged base); k1 k3 = 1.5.
      k3: 1.0
