# The paper's parameters (paper §5; docs/design.md-4): k1 = 0.8, k2 = 2.5, k3 = 3,
# kappa_p = 1.5, kappa_u = 1, kappa_o = 1, T = 4 s, dt = 0.05 s. Every robot keeps its
# model file's governor: and stabilizer: blocks (the Husky's model_margin for the
# realistic plant; the Jackal's BARN tuning). `drake-nav bench table1` uses this.
description: the paper's parameters (Table 1)
robots: {}
