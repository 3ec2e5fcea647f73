p_IG_m: [0.04, -0.03]   # two values: not a lever arm
