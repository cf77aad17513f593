description: experiment x6
robots:
  husky_a200:
    governor: {kappa_u: 30.0, kappa_o: 40.0, kappa_p: 10.0, horizon: 2.5, model_margin: 0.055, max_heading_rate: 1.2, cruise_margin: 0.3}
    stabilizer: {k1: 1.5}
