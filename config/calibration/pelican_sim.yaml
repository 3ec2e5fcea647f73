# Sensor extrinsics of the simulated Pelican, in the form `roost calibrate extrinsics` writes and
# `roost sim|run --calibration FILE` loads into the estimator (estimator.filter.calibration).
# Frames: I = IMU (= body, FLU), M = magnetometer; world field in site ENU.
p_IG_m: [0.04, -0.03, 0.18]        # GPS antenna phase centre in I
rpy_IM_rad: [0.01, -0.005, 0.02]   # magnetometer orientation, z-y-x Euler (q_IM)
m_W_ut: [0.8, 21.5, -42.8]         # world magnetic field, ENU, µT
hard_iron_M_ut: [3.0, -2.0, 1.0]   # removed from every magnetometer sample
p_IP_m: [0.03, 0.05, 0.04]         # static pressure port in I
