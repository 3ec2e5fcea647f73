# Camera realism profile "ideal": a camera without imaging errors, for isolating other error
# sources. Its lens, intrinsics and mount are still the airframe's (calibrated as usual).
camera:
  noise_dn: 0.0           # no pixel noise
  exposure_ns: 2.0e6
  gain_walk_sigma: 0.0    # constant brightness
  gain_tau_s: 5.0
  blur_samples: 1         # no motion blur
  blur_px_per_sample: 0.5
  stamp_errors: false     # frames stamped at their exposure
  lens_psf_sigma_px: 0.0  # a perfect lens
